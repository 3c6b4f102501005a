#pragma once
// Tokenizers that reproduce Hugging Face's slow tokenizers on sentence pairs.

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

namespace cohex::model {

/// A tokenised pair, ready for a model.
struct Encoding {
  std::vector<std::string> tokens;        // token strings, special tokens included
  std::vector<long long> input_ids;       // vocabulary ids
  std::vector<long long> token_type_ids;  // segment ids (all 0 for models without segments)
};

/// Base class of the tokenizers (SentencePiece for DeBERTa-v2/v3, WordPiece for BERT,
/// byte-level BPE for RoBERTa).
class Tokenizer {
 public:
  virtual ~Tokenizer() = default;

  /// Tokenises a (premise, hypothesis) pair with the model's special tokens. `max_length` > 0
  /// truncates with Hugging Face's `longest_first` strategy so that the result, special tokens
  /// included, is at most that long; 0 means no truncation.
  virtual Encoding encode_pair(const std::string& first,
                               const std::string& second,
                               int max_length) const = 0;

  /// The padding id.
  virtual long long pad_id() const = 0;

  /// Copies the tokenizer's files (vocabulary, special-token maps) into `dir`, so that a saved
  /// model folder is self-contained.
  virtual void save(const std::filesystem::path& dir) const = 0;
};

/// Removes tokens from the ends of `a` and `b` as Hugging Face's `longest_first` truncation does
/// (transformers 4.27 `truncate_sequences`) until a.size() + b.size() <= budget.
void truncate_longest_first(std::vector<int>* a, std::vector<int>* b, int budget);

/// Loads the tokenizer of a Hugging Face model folder, chosen by config.json's model_type.
std::unique_ptr<Tokenizer> load_tokenizer(const std::filesystem::path& dir);

}  // namespace cohex::model
