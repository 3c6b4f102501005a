#pragma once
// BERT's WordPiece tokenizer (vocab.txt), reproducing transformers 4.27's slow BertTokenizer.

#include <filesystem>
#include <set>
#include <string>
#include <unordered_map>
#include <vector>

#include "model/tokenizer_common.h"

namespace cohex::model {

/// BertTokenizer: BasicTokenizer (drop NUL/U+FFFD/control characters, whitespace to spaces,
/// spaces around CJK ideographs, split on whitespace, lower-case and strip accents (NFD, drop Mn)
/// when do_lower_case, split off punctuation) then WordpieceTokenizer (greedy longest match
/// first, "##" continuation pieces, [UNK] for a word that cannot be covered or is longer than 100
/// characters). Pairs are `[CLS] A [SEP] B [SEP]` with token_type_ids 0 through the first [SEP].
///
/// tokenizer_config.json keys honoured: do_lower_case (default true, as BertTokenizer's),
/// do_basic_tokenize, never_split, tokenize_chinese_chars, strip_accents.
class BertTokenizer : public PretrainedTokenizer {
 public:
  /// Loads `dir`/vocab.txt (one token per line, the line number is the id) and the folder's
  /// tokenizer files. UserError naming the file when vocab.txt is absent.
  explicit BertTokenizer(const std::filesystem::path& dir);

  /// BasicTokenizer.tokenize alone (no WordPiece), for tests.
  std::vector<std::string> basic_tokenize(const std::string& text) const;

  /// WordpieceTokenizer.tokenize of one basic token, for tests.
  std::vector<std::string> wordpiece(const std::string& word) const;

 protected:
  std::vector<std::string> tokenize_chunk(const std::string& text) const override;
  std::optional<long long> vocab_id(const std::string& token) const override;
  long long vocab_size() const override { return static_cast<long long>(vocab_.size()); }
  int num_special_tokens_pair() const override { return 3; }
  Encoding build_pair(const std::vector<std::string>& a_tokens,
                      const std::vector<long long>& a_ids,
                      const std::vector<std::string>& b_tokens,
                      const std::vector<long long>& b_ids) const override;

 private:
  std::unordered_map<std::string, long long> vocab_;
  bool do_basic_tokenize_ = true;
  bool tokenize_chinese_chars_ = true;
  int strip_accents_ = -1;             // -1: follow do_lower_case (None), 0: never, 1: always
  std::set<std::string> never_split_;  // BasicTokenizer's never_split (config)
  std::set<std::string> all_special_;  // all_special_tokens, never split by BasicTokenizer
  std::string unk_token_;
};

}  // namespace cohex::model
