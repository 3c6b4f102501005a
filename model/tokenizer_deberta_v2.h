#pragma once
// DeBERTa-v2/v3's tokenizer: SentencePiece (spm.model), reproducing transformers 4.27's slow
// DebertaV2Tokenizer.

#include <filesystem>
#include <memory>

#include "model/sentencepiece.h"
#include "model/tokenizer_common.h"

namespace cohex::model {

/// DebertaV2Tokenizer: `[CLS] A [SEP] B [SEP]`, token_type_ids 0 through the first [SEP] and 1
/// after. Pieces come from SentencePiece's Encode (its own normalisation, e.g. nmt_nfkc and
/// whitespace folding); pieces outside the vocabulary become [UNK] (SPMTokenizer.tokenize).
/// tokenizer_config.json's do_lower_case (lower-case before SentencePiece) and split_by_punct
/// (each punctuation character encoded as its own word) are honoured. Special tokens missing
/// from the SentencePiece vocabulary ([MASK] in the released models) get the ids after it.
class DebertaV2Tokenizer : public PretrainedTokenizer {
 public:
  /// Loads `dir`/spm.model and the folder's tokenizer files. UserError naming the file when
  /// spm.model is absent or unreadable.
  explicit DebertaV2Tokenizer(const std::filesystem::path& dir);

 protected:
  std::vector<std::string> tokenize_chunk(const std::string& text) const override;
  std::optional<long long> vocab_id(const std::string& token) const override;
  long long vocab_size() const override;
  int num_special_tokens_pair() const override { return 3; }
  Encoding build_pair(const std::vector<std::string>& a_tokens,
                      const std::vector<long long>& a_ids,
                      const std::vector<std::string>& b_tokens,
                      const std::vector<long long>& b_ids) const override;

 private:
  /// Appends the pieces of `text` (one SentencePiece call) to `out`, unknown ones as [UNK].
  void encode_pieces(const std::string& text, std::vector<std::string>* out) const;

  std::unique_ptr<SentencePiece> spm_;
  bool split_by_punct_ = false;
};

}  // namespace cohex::model
