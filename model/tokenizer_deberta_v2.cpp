#include "model/tokenizer_deberta_v2.h"

#include "core/error.h"
#include "core/file_util.h"
#include "model/unicode.h"

namespace cohex::model {
namespace fs = std::filesystem;

namespace {

// BERT's _is_punctuation, which SPMTokenizer._run_split_on_punc reuses: ASCII non-alphanumeric
// symbols plus Unicode P*.
bool is_punctuation(char32_t cp) {
  if ((cp >= 33 && cp <= 47) || (cp >= 58 && cp <= 64) || (cp >= 91 && cp <= 96) ||
      (cp >= 123 && cp <= 126)) {
    return true;
  }
  return unicode::char_class(cp) == unicode::CharClass::kPunctuation;
}

}  // namespace

DebertaV2Tokenizer::DebertaV2Tokenizer(const fs::path& dir) : PretrainedTokenizer(dir) {
  fs::path model = dir / "spm.model";
  if (!fs::exists(model)) throw UserError(model.string() + ": file not found");
  spm_ = std::make_unique<SentencePiece>(model);
  keep_file("spm.model", read_file(model));
  lower_case_ = config_bool("do_lower_case", false);
  split_by_punct_ = config_bool("split_by_punct", false);
  // DebertaV2Tokenizer.__init__ defaults; all are plain strings.
  SpecialTokenMap defaults;
  defaults.bos = SpecialToken{"[CLS]"};
  defaults.eos = SpecialToken{"[SEP]"};
  defaults.unk = SpecialToken{"[UNK]"};
  defaults.sep = SpecialToken{"[SEP]"};
  defaults.pad = SpecialToken{"[PAD]"};
  defaults.cls = SpecialToken{"[CLS]"};
  defaults.mask = SpecialToken{"[MASK]"};
  init_special_tokens(std::move(defaults));
  if (!special_tokens().cls || !special_tokens().sep) {
    throw UserError(dir.string() + ": the tokenizer needs a cls_token and a sep_token");
  }
}

void DebertaV2Tokenizer::encode_pieces(const std::string& text,
                                       std::vector<std::string>* out) const {
  // SPMTokenizer.tokenize: pieces outside the vocabulary (SentencePiece's unknown surface
  // strings) and "<unk>" become "[UNK]".
  const int unk = spm_->unk_id();
  for (int id : spm_->encode(text)) {
    std::string piece = id == unk ? "[UNK]" : spm_->id_to_piece(id);
    if (piece == "<unk>") piece = "[UNK]";
    out->push_back(std::move(piece));
  }
}

std::vector<std::string> DebertaV2Tokenizer::tokenize_chunk(const std::string& text) const {
  std::string input = text;
  if (lower_case_) input = unicode::encode_utf8(unicode::to_lower(unicode::decode_utf8(text)));
  std::vector<std::string> pieces;
  if (!split_by_punct_) {
    encode_pieces(input, &pieces);
    return pieces;
  }
  // _run_split_on_punc: every punctuation character is a word of its own; the runs between
  // them (spaces included) are words; each word is encoded separately.
  std::u32string chars = unicode::decode_utf8(input);
  std::u32string word;
  for (char32_t c : chars) {
    if (is_punctuation(c)) {
      if (!word.empty()) encode_pieces(unicode::encode_utf8(word), &pieces);
      word.clear();
      encode_pieces(unicode::encode_utf8(std::u32string(1, c)), &pieces);
    } else {
      word.push_back(c);
    }
  }
  if (!word.empty()) encode_pieces(unicode::encode_utf8(word), &pieces);
  return pieces;
}

std::optional<long long> DebertaV2Tokenizer::vocab_id(const std::string& token) const {
  // DebertaV2Tokenizer._convert_token_to_id is PieceToId, the unknown id for absent pieces.
  return spm_->piece_to_id(token);
}

long long DebertaV2Tokenizer::vocab_size() const { return spm_->piece_size(); }

Encoding DebertaV2Tokenizer::build_pair(const std::vector<std::string>& a_tokens,
                                        const std::vector<long long>& a_ids,
                                        const std::vector<std::string>& b_tokens,
                                        const std::vector<long long>& b_ids) const {
  return cls_sep_pair(a_tokens, a_ids, b_tokens, b_ids);
}

}  // namespace cohex::model
