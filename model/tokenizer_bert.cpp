#include "model/tokenizer_bert.h"

#include <sstream>

#include "core/error.h"
#include "model/unicode.h"

namespace cohex::model {
namespace fs = std::filesystem;
using unicode::CharClass;

namespace {

// Word pieces longer than this (in characters) become [UNK] (WordpieceTokenizer default).
constexpr size_t kMaxInputCharsPerWord = 100;

// tokenization_bert.py _is_whitespace: space, \t, \n, \r and Zs.
bool is_bert_whitespace(char32_t c) {
  return c == ' ' || c == '\t' || c == '\n' || c == '\r' ||
         unicode::char_class(c) == CharClass::kSpaceSeparator;
}

// _is_control: C* except \t, \n, \r (which count as whitespace).
bool is_bert_control(char32_t c) {
  if (c == '\t' || c == '\n' || c == '\r') return false;
  return unicode::char_class(c) == CharClass::kOther;
}

// _is_punctuation: ASCII non-alphanumeric symbols (so "^", "$", "`" too) and Unicode P*.
bool is_bert_punctuation(char32_t c) {
  if ((c >= 33 && c <= 47) || (c >= 58 && c <= 64) || (c >= 91 && c <= 96) ||
      (c >= 123 && c <= 126)) {
    return true;
  }
  return unicode::char_class(c) == CharClass::kPunctuation;
}

// BasicTokenizer._is_chinese_char: the CJK Unified Ideographs blocks (not Hangul, kana).
bool is_cjk(char32_t c) {
  return (c >= 0x4E00 && c <= 0x9FFF) || (c >= 0x3400 && c <= 0x4DBF) ||
         (c >= 0x20000 && c <= 0x2A6DF) || (c >= 0x2A700 && c <= 0x2B73F) ||
         (c >= 0x2B740 && c <= 0x2B81F) || (c >= 0x2B820 && c <= 0x2CEAF) ||
         (c >= 0xF900 && c <= 0xFAFF) || (c >= 0x2F800 && c <= 0x2FA1F);
}

// Python's str.split() with no argument.
std::vector<std::u32string> split_whitespace(const std::u32string& text) {
  std::vector<std::u32string> out;
  std::u32string cur;
  for (char32_t c : text) {
    if (unicode::is_python_space(c)) {
      if (!cur.empty()) out.push_back(std::move(cur));
      cur.clear();
    } else {
      cur.push_back(c);
    }
  }
  if (!cur.empty()) out.push_back(std::move(cur));
  return out;
}

}  // namespace

BertTokenizer::BertTokenizer(const fs::path& dir) : PretrainedTokenizer(dir) {
  fs::path vocab_path = dir / "vocab.txt";
  if (!fs::exists(vocab_path)) throw UserError(vocab_path.string() + ": file not found");
  // load_vocab: each line, without its "\n", is a token; its line number is its id (a repeated
  // token keeps the last line's id).
  // Python reads it in text mode, so "\r\n" and "\r" end lines too.
  std::string raw = read_and_keep("vocab.txt"), bytes;
  bytes.reserve(raw.size());
  for (size_t i = 0; i < raw.size(); ++i) {
    if (raw[i] != '\r') {
      bytes.push_back(raw[i]);
    } else if (i + 1 >= raw.size() || raw[i + 1] != '\n') {
      bytes.push_back('\n');
    }
  }
  long long index = 0;
  size_t pos = 0;
  while (pos < bytes.size()) {
    size_t nl = bytes.find('\n', pos);
    size_t end = nl == std::string::npos ? bytes.size() : nl;
    vocab_[bytes.substr(pos, end - pos)] = index++;
    pos = end + 1;
  }
  lower_case_ = config_bool("do_lower_case", true);
  do_basic_tokenize_ = config_bool("do_basic_tokenize", true);
  tokenize_chinese_chars_ = config_bool("tokenize_chinese_chars", true);
  auto sa = config_.find("strip_accents");
  if (sa != config_.end() && !sa->is_null()) strip_accents_ = config_bool("strip_accents", false);
  auto ns = config_.find("never_split");
  if (ns != config_.end() && !ns->is_null()) {
    if (!ns->is_array()) {
      throw UserError((dir / "tokenizer_config.json").string() +
                      ": never_split: expected a list of strings");
    }
    for (const auto& v : *ns) {
      if (!v.is_string()) {
        throw UserError((dir / "tokenizer_config.json").string() +
                        ": never_split: expected a list of strings");
      }
      never_split_.insert(v.get<std::string>());
    }
  }
  SpecialTokenMap defaults;  // BertTokenizer.__init__ defaults (plain strings)
  defaults.unk = SpecialToken{"[UNK]"};
  defaults.sep = SpecialToken{"[SEP]"};
  defaults.pad = SpecialToken{"[PAD]"};
  defaults.cls = SpecialToken{"[CLS]"};
  defaults.mask = SpecialToken{"[MASK]"};
  init_special_tokens(std::move(defaults));
  if (!special_tokens().cls || !special_tokens().sep) {
    throw UserError(dir.string() + ": the tokenizer needs a cls_token and a sep_token");
  }
  for (const auto& t : special_tokens().all()) all_special_.insert(t.content);
  unk_token_ = special_tokens().unk->content;
}

std::optional<long long> BertTokenizer::vocab_id(const std::string& token) const {
  auto it = vocab_.find(token);
  if (it == vocab_.end()) return std::nullopt;
  return it->second;
}

std::vector<std::string> BertTokenizer::basic_tokenize(const std::string& text) const {
  // _clean_text, then _tokenize_chinese_chars.
  std::u32string cleaned;
  for (char32_t c : unicode::decode_utf8(text)) {
    if (c == 0 || c == 0xFFFD || is_bert_control(c)) continue;
    if (is_bert_whitespace(c)) {
      cleaned.push_back(' ');
    } else if (tokenize_chinese_chars_ && is_cjk(c)) {
      cleaned += U' ';
      cleaned.push_back(c);
      cleaned += U' ';
    } else {
      cleaned.push_back(c);
    }
  }
  std::vector<std::string> split_tokens;
  for (std::u32string token : split_whitespace(cleaned)) {
    auto never = [this](const std::string& t) {
      return never_split_.count(t) > 0 || all_special_.count(t) > 0;
    };
    if (!never(unicode::encode_utf8(token))) {
      if (lower_case_) {
        token = unicode::to_lower(token);
        if (strip_accents_ != 0) token = unicode::strip_accents(token);
      } else if (strip_accents_ == 1) {
        token = unicode::strip_accents(token);
      }
    }
    std::string utf8 = unicode::encode_utf8(token);
    if (never(utf8)) {  // _run_split_on_punc keeps never-split tokens whole
      split_tokens.push_back(utf8);
      continue;
    }
    std::u32string word;
    for (char32_t c : token) {
      if (is_bert_punctuation(c)) {
        if (!word.empty()) split_tokens.push_back(unicode::encode_utf8(word));
        word.clear();
        split_tokens.push_back(unicode::encode_utf8(std::u32string(1, c)));
      } else {
        word.push_back(c);
      }
    }
    if (!word.empty()) split_tokens.push_back(unicode::encode_utf8(word));
  }
  // whitespace_tokenize(" ".join(split_tokens)): pieces holding spaces (possible only for
  // never-split tokens, or after lower-casing) are split again.
  std::vector<std::string> out;
  for (const auto& t : split_tokens) {
    for (const auto& w : split_whitespace(unicode::decode_utf8(t))) {
      out.push_back(unicode::encode_utf8(w));
    }
  }
  return out;
}

std::vector<std::string> BertTokenizer::wordpiece(const std::string& text) const {
  std::vector<std::string> out;
  for (const auto& word : split_whitespace(unicode::decode_utf8(text))) {
    if (word.size() > kMaxInputCharsPerWord) {
      out.push_back(unk_token_);
      continue;
    }
    std::vector<std::string> pieces;
    size_t start = 0;
    bool bad = false;
    while (start < word.size()) {
      size_t end = word.size();
      std::string found;
      while (start < end) {
        std::string sub = unicode::encode_utf8(word.substr(start, end - start));
        if (start > 0) sub = "##" + sub;
        if (vocab_.count(sub)) {
          found = std::move(sub);
          break;
        }
        --end;
      }
      if (found.empty()) {
        bad = true;
        break;
      }
      pieces.push_back(std::move(found));
      start = end;
    }
    if (bad) {
      out.push_back(unk_token_);
    } else {
      out.insert(out.end(), pieces.begin(), pieces.end());
    }
  }
  return out;
}

std::vector<std::string> BertTokenizer::tokenize_chunk(const std::string& text) const {
  if (!do_basic_tokenize_) return wordpiece(text);
  std::vector<std::string> out;
  for (const auto& token : basic_tokenize(text)) {
    if (never_split_.count(token)) {
      out.push_back(token);
    } else {
      for (auto& p : wordpiece(token)) out.push_back(std::move(p));
    }
  }
  return out;
}

Encoding BertTokenizer::build_pair(const std::vector<std::string>& a_tokens,
                                   const std::vector<long long>& a_ids,
                                   const std::vector<std::string>& b_tokens,
                                   const std::vector<long long>& b_ids) const {
  return cls_sep_pair(a_tokens, a_ids, b_tokens, b_ids);
}

}  // namespace cohex::model
