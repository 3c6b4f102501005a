#pragma once
// RoBERTa's byte-level BPE tokenizer (vocab.json + merges.txt), reproducing transformers 4.27's
// slow RobertaTokenizer (GPT2Tokenizer's algorithm).

#include <filesystem>
#include <map>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

#include "model/tokenizer_common.h"

namespace cohex::model {

/// RobertaTokenizer: the text is cut with GPT-2's pre-tokenisation pattern
/// `'s|'t|'re|'ve|'m|'ll|'d| ?\p{L}+| ?\p{N}+| ?[^\s\p{L}\p{N}]+|\s+(?!\S)|\s+`, each piece's
/// UTF-8 bytes are mapped to printable characters (bytes_to_unicode), then merged by BPE rank.
/// Pairs are `<s> A </s></s> B </s>`, token_type_ids all 0. tokenizer_config.json's
/// add_prefix_space is honoured; special tokens are AddedTokens (`<mask>` swallows the space
/// before it), as RobertaTokenizer.__init__ makes them.
class RobertaTokenizer : public PretrainedTokenizer {
 public:
  /// Loads `dir`/vocab.json, `dir`/merges.txt and the folder's tokenizer files. UserError naming
  /// the file when one is absent or malformed.
  explicit RobertaTokenizer(const std::filesystem::path& dir);

  /// The pre-tokenisation of `text` (the pattern's matches, in order), for tests.
  static std::vector<std::string> pre_tokenize(const std::string& text);

  /// The BPE merge of one pre-token (already byte-encoded), for tests.
  std::vector<std::string> bpe(const std::string& byte_encoded) const;

 protected:
  std::vector<std::string> tokenize_chunk(const std::string& text) const override;
  std::optional<long long> vocab_id(const std::string& token) const override;
  long long vocab_size() const override { return static_cast<long long>(encoder_.size()); }
  int num_special_tokens_pair() const override { return 4; }
  Encoding build_pair(const std::vector<std::string>& a_tokens,
                      const std::vector<long long>& a_ids,
                      const std::vector<std::string>& b_tokens,
                      const std::vector<long long>& b_ids) const override;
  std::string prepare_for_tokenization(const std::string& text) const override;

 private:
  std::unordered_map<std::string, long long> encoder_;        // vocab.json
  std::map<std::pair<std::string, std::string>, int> ranks_;  // merges.txt line -> rank
  std::string byte_encoder_[256];                             // byte -> UTF-8 of its character
  bool add_prefix_space_ = false;
};

}  // namespace cohex::model
