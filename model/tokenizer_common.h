#pragma once
// What Hugging Face's slow tokenizers share (transformers 4.27 PreTrainedTokenizer): special
// tokens read from the folder's tokenizer files, added tokens, splitting the text on them before
// the model's own tokenisation, lower-casing that spares them, and pair encoding with
// `longest_first` truncation. The three tokenizers of the zoo derive from PretrainedTokenizer.

#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "core/json_fields.h"
#include "model/tokenizer.h"

namespace cohex::model {

/// A special or added token and how it treats the whitespace beside it. Hugging Face keeps
/// either a plain string (which strips the whitespace on both sides when found in text) or an
/// AddedToken (which strips only where lstrip/rstrip say).
struct SpecialToken {
  std::string content;       // the token's text, e.g. "[CLS]"
  bool added_token = false;  // an AddedToken (else a plain string: strips both sides)
  bool lstrip = false;       // AddedToken.lstrip: swallows the whitespace on its left
  bool rstrip = false;       // AddedToken.rstrip: swallows the whitespace on its right
};

/// The named special tokens (Hugging Face's SPECIAL_TOKENS_ATTRIBUTES); unset ones are absent.
struct SpecialTokenMap {
  std::optional<SpecialToken> bos, eos, unk, sep, pad, cls, mask;
  std::vector<SpecialToken> additional;  // additional_special_tokens

  /// All tokens in Hugging Face's order (bos, eos, unk, sep, pad, cls, mask, additional),
  /// duplicates (by content) removed: `all_special_tokens_extended`.
  std::vector<SpecialToken> all() const;
};

/// Base of the zoo's tokenizers: reproduces PreTrainedTokenizer.tokenize / encode_plus for pairs.
///
/// A subclass loads its vocabulary, then calls init_special_tokens(); it supplies the model's
/// own tokenisation of a text chunk, the vocabulary lookup and the pair layout.
class PretrainedTokenizer : public Tokenizer {
 public:
  Encoding encode_pair(const std::string& first,
                       const std::string& second,
                       int max_length) const override;
  long long pad_id() const override;
  void save(const std::filesystem::path& dir) const override;

  /// Tokens of one text, as PreTrainedTokenizer.tokenize: lower-casing (when the tokenizer
  /// does) that spares special tokens, splitting on special and added tokens with their
  /// whitespace rules, then tokenize_chunk on the rest.
  std::vector<std::string> tokenize(const std::string& text) const;

  /// The id of a token: added tokens first, then the vocabulary, else the unknown token's id.
  long long token_to_id(const std::string& token) const;

  /// The special tokens in effect (after tokenizer_config.json and special_tokens_map.json).
  const SpecialTokenMap& special_tokens() const { return special_; }

  /// Number of ids in the vocabulary plus added tokens (Hugging Face's len(tokenizer)).
  long long size() const { return vocab_size() + static_cast<long long>(added_ids_.size()); }

 protected:
  /// Reads tokenizer_config.json (kept in config_) and remembers the folder. Absent files are
  /// fine; a malformed one is a UserError naming it.
  explicit PretrainedTokenizer(const std::filesystem::path& dir);

  /// Resolves the special tokens: `defaults` (the tokenizer class's), then tokenizer_config.json
  /// values, passed through `wrap` (RoBERTa turns plain strings into AddedTokens there, as its
  /// __init__ does), then special_tokens_map.json; then adds added_tokens.json and every special
  /// token missing from the vocabulary as new ids (sanitize_special_tokens).
  void init_special_tokens(SpecialTokenMap defaults, void (*wrap)(SpecialTokenMap*) = nullptr);

  /// Keeps a file's bytes so that save() can write it back unchanged.
  void keep_file(const std::string& name, std::string bytes);

  /// Reads a file of the folder and keeps it for save().
  std::string read_and_keep(const std::string& name);

  /// A boolean of tokenizer_config.json (`fallback` when absent or null).
  bool config_bool(const std::string& key, bool fallback) const;

  /// The model's tokenisation of a chunk of text holding no special token (`_tokenize`).
  virtual std::vector<std::string> tokenize_chunk(const std::string& text) const = 0;

  /// The vocabulary id of a token, nullopt when absent (a vocabulary that maps every string,
  /// as SentencePiece's PieceToId does, may return its unknown id instead).
  virtual std::optional<long long> vocab_id(const std::string& token) const = 0;

  /// The vocabulary size (without added tokens).
  virtual long long vocab_size() const = 0;

  /// Number of special tokens a pair adds (3 for [CLS] A [SEP] B [SEP]).
  virtual int num_special_tokens_pair() const = 0;

  /// Assembles the pair with special tokens and segment ids (build_inputs_with_special_tokens,
  /// create_token_type_ids_from_sequences). The inputs are already truncated.
  virtual Encoding build_pair(const std::vector<std::string>& a_tokens,
                              const std::vector<long long>& a_ids,
                              const std::vector<std::string>& b_tokens,
                              const std::vector<long long>& b_ids) const = 0;

  /// `[CLS] A [SEP] B [SEP]` with token_type_ids 0 through the first [SEP] and 1 after: the
  /// pair layout BERT and DeBERTa-v2 share (their build_pair calls this).
  Encoding cls_sep_pair(const std::vector<std::string>& a_tokens,
                        const std::vector<long long>& a_ids,
                        const std::vector<std::string>& b_tokens,
                        const std::vector<long long>& b_ids) const;

  /// Text to tokenise in place of `text` (prepare_for_tokenization; RoBERTa's prefix space).
  virtual std::string prepare_for_tokenization(const std::string& text) const { return text; }

  /// Whether tokenize() lower-cases the text first (Hugging Face: a do_lower_case attribute).
  bool lower_case_ = false;

  std::filesystem::path dir_;
  Json config_ = Json::object();  // tokenizer_config.json ({} when absent)

 private:
  SpecialTokenMap special_;
  std::vector<SpecialToken> no_split_;          // special + added tokens, sorted by content
  std::map<std::string, long long> added_ids_;  // added_tokens_encoder
  std::map<std::string, std::string> files_;    // file name -> bytes, for save()
  long long unk_id_ = 0;
};

/// Parses one special-token value of a tokenizer file: a string, or an AddedToken object
/// ({"content": ..., "lstrip": ..., "rstrip": ...}). `where` names the file and key for errors.
SpecialToken parse_special_token(const Json& value, const std::string& where);

}  // namespace cohex::model
