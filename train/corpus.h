#pragma once
// Pre-training corpora: texts from files, tokenised once for a DeBERTa-v2/v3
// tokenizer, with what masking needs per token (which tokens may be masked, where words start).
//
// A corpus file is read by its name:
//   .jsonl        one JSON object per line: {"text": ..., "text_pair": ...} ("text_pair"
//                 optional; Hugging Face's names), other keys refused
//   .json         a cohex triplet dataset (generator output): its (premise, hypothesis) pairs
//   .csv / .tsv   a split file (the authors' preprocessed/train.csv layout): its pairs
//   anything else plain text, one example per non-empty line
// Pair files carry task types, so the held-out (unseen) task types can be refused there; plain
// text cannot be checked and is the user's responsibility (the README says so).

#include <torch/types.h>

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "model/classifier.h"
#include "model/tokenizer_common.h"

namespace cohex::train {

/// One example's text: a single text, or a pair encoded as [CLS] text [SEP] text_pair [SEP].
struct CorpusText {
  std::string text;       // the (first) text
  std::string text_pair;  // the second text of a pair; empty for a single text
  std::string task_type;  // the task type of a pair record ("" when the file has none)
  std::string source;     // "FILE:LINE" or "FILE: record N", for messages
};

/// Reads every example of `files` in order (formats above). Records whose task_type is one of
/// `excluded_task_types` are a UserError naming the file and the record (held-out task types
/// must never reach pre-training). Empty files are fine; a missing or malformed file is a
/// UserError naming it (and the line).
std::vector<CorpusText> read_corpus(const std::vector<std::string>& files,
                                    const std::vector<std::string>& excluded_task_types);

/// A tokenised corpus: token ids per example, flattened, with per-token flags.
class TokenizedCorpus {
 public:
  /// Number of examples.
  int64_t size() const { return static_cast<int64_t>(offsets_.size()) - 1; }
  /// Tokens of all examples (special tokens included).
  int64_t tokens() const { return static_cast<int64_t>(ids_.size()); }
  /// Tokens of example `row`.
  int64_t length(int64_t row) const;
  /// Every example's length, for group_by_length.
  std::vector<int64_t> lengths() const;

  /// Adds one encoded example: ids, segment ids, whether each token may be masked, whether it
  /// starts a word.
  void add(const std::vector<int64_t>& ids,
           const std::vector<int64_t>& segments,
           const std::vector<bool>& maskable,
           const std::vector<bool>& word_start);

  /// The examples `rows` padded to the longest of them: input_ids [batch, seq] (pad_id),
  /// attention_mask, token_type_ids (when `with_token_types`); `maskable` [batch, seq] bool
  /// (false on special tokens and padding) and `word_index` [batch, seq] int64 (the token's
  /// word, counted from 0 per row; −1 where not maskable).
  struct Batch {
    model::Batch inputs;
    torch::Tensor maskable;
    torch::Tensor word_index;
  };
  Batch batch(const std::vector<int64_t>& rows, int64_t pad_id, bool with_token_types) const;

 private:
  std::vector<int32_t> ids_;
  std::vector<int8_t> segments_;
  std::vector<uint8_t> flags_;       // bit 0: maskable, bit 1: starts a word
  std::vector<int64_t> offsets_{0};  // example i is [offsets_[i], offsets_[i + 1])
};

/// Encodes `texts` with `tokenizer` as Hugging Face does (single: [CLS] A [SEP]; pair:
/// encode_pair), truncated to `max_length` tokens (longest_first for pairs). A token may be
/// masked unless it is one of the special tokens the layout adds ([CLS], [SEP]); a token starts
/// a word when its piece begins with SentencePiece's "▁" or follows a special token.
TokenizedCorpus tokenize_corpus(const std::vector<CorpusText>& texts,
                                const model::PretrainedTokenizer& tokenizer,
                                int max_length);

/// What `cohex vocab` is asked to do.
struct VocabOptions {
  std::vector<std::string> inputs;               // corpus files (read_corpus formats; a
                                                 // coexp:REL path is inside the authors' data)
  std::vector<std::string> excluded_task_types;  // refused in pair files (held-out task types)
  std::filesystem::path out;                     // the vocabulary folder (written atomically)
  int vocab_size = 8000;                         // SentencePiece pieces wanted (a soft limit)
  std::string architecture;  // optional architecture config; written as out/config.json with
                             // vocab_size set, so `out` is a model.init of train and pretrain
  bool force = false;        // take an `out` that is not a previous vocab output
};

/// What was made.
struct VocabResult {
  int pieces = 0;           // SentencePiece pieces
  long long size = 0;       // tokenizer size ([MASK] included): the embedding rows needed
  long long sentences = 0;  // texts trained on (a pair gives two)
};

/// Trains a DeBERTa-v3-style SentencePiece vocabulary (model/deberta_v3_vocab.h) on the texts
/// of the corpus files (each text of a pair a sentence) and writes `out` atomically under the
/// output-folder rule (core/output_dir.h).
VocabResult build_vocabulary(const VocabOptions& options);

}  // namespace cohex::train
