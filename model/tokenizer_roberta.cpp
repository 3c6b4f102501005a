#include "model/tokenizer_roberta.h"

#include <climits>
#include <cstdint>
#include <limits>

#include "core/error.h"
#include "model/unicode.h"

namespace cohex::model {
namespace fs = std::filesystem;
using unicode::CharClass;

namespace {

bool is_letter(char32_t c) { return unicode::char_class(c) == CharClass::kLetter; }
bool is_number(char32_t c) { return unicode::char_class(c) == CharClass::kNumber; }
bool is_space(char32_t c) { return unicode::is_regex_space(c); }
bool is_other(char32_t c) { return !is_space(c) && !is_letter(c) && !is_number(c); }

// RobertaTokenizer.__init__ wraps plain-string special tokens into AddedTokens; only the mask
// token swallows the whitespace on its left ("behaves like a normal word").
void wrap_roberta_tokens(SpecialTokenMap* map) {
  for (auto* slot : {&map->bos, &map->eos, &map->sep, &map->cls, &map->unk, &map->pad}) {
    if (*slot && !(*slot)->added_token) (*slot)->added_token = true;
  }
  if (map->mask && !map->mask->added_token) {
    map->mask->added_token = true;
    map->mask->lstrip = true;
  }
}

// Python's str.splitlines-free read of a text-mode file: "\r\n" and "\r" become "\n".
std::string universal_newlines(const std::string& raw) {
  std::string out;
  out.reserve(raw.size());
  for (size_t i = 0; i < raw.size(); ++i) {
    if (raw[i] != '\r') {
      out.push_back(raw[i]);
    } else if (i + 1 >= raw.size() || raw[i + 1] != '\n') {
      out.push_back('\n');
    }
  }
  return out;
}

}  // namespace

RobertaTokenizer::RobertaTokenizer(const fs::path& dir) : PretrainedTokenizer(dir) {
  // bytes_to_unicode: printable Latin-1 bytes map to themselves, the other 68 bytes to U+0100..
  int n = 0;
  for (int b = 0; b < 256; ++b) {
    bool printable = (b >= '!' && b <= '~') || (b >= 0xA1 && b <= 0xAC) || (b >= 0xAE);
    std::string s;
    unicode::append_utf8(printable ? b : 256 + n++, &s);
    byte_encoder_[b] = s;
  }

  fs::path vocab_path = dir / "vocab.json", merges_path = dir / "merges.txt";
  for (const auto& p : {vocab_path, merges_path}) {
    if (!fs::exists(p)) throw UserError(p.string() + ": file not found");
  }
  Json vocab = parse_json(read_and_keep("vocab.json"), vocab_path.string());
  if (!vocab.is_object()) throw UserError(vocab_path.string() + ": expected a JSON object");
  for (auto it = vocab.begin(); it != vocab.end(); ++it) {
    // A negative id (or one past int64, which reads back negative) would index the embedding
    // out of range, and encode_pair keeps ids as int (an embedding table has fewer rows), so an
    // id past INT32_MAX came out negative; Hugging Face's reader would take both (found by
    // fuzz/tokenizer_bpe_fuzz.cpp).
    if (!it.value().is_number_integer() || it.value().get<long long>() < 0 ||
        it.value().get<long long>() > std::numeric_limits<int32_t>::max()) {
      throw UserError(vocab_path.string() + ": token \"" + it.key() +
                      "\": expected an integer id from 0 to 2147483647, got " + it.value().dump());
    }
    encoder_[it.key()] = it.value().get<long long>();
  }
  // GPT2Tokenizer: merges_handle.read().split("\n")[1:-1] (the "#version" line and the part
  // after the last newline are skipped); the rank is the index in that list.
  std::string merges = universal_newlines(read_and_keep("merges.txt"));
  std::vector<std::string> lines;
  size_t pos = 0;
  while (true) {
    size_t nl = merges.find('\n', pos);
    if (nl == std::string::npos) {
      lines.push_back(merges.substr(pos));
      break;
    }
    lines.push_back(merges.substr(pos, nl - pos));
    pos = nl + 1;
  }
  for (size_t i = 1; i + 1 < lines.size(); ++i) {
    std::vector<std::string> parts;
    std::u32string cur;
    for (char32_t c : unicode::decode_utf8(lines[i])) {
      if (unicode::is_python_space(c)) {
        if (!cur.empty()) parts.push_back(unicode::encode_utf8(cur));
        cur.clear();
      } else {
        cur.push_back(c);
      }
    }
    if (!cur.empty()) parts.push_back(unicode::encode_utf8(cur));
    if (parts.size() == 2) ranks_[{parts[0], parts[1]}] = static_cast<int>(i - 1);
  }

  add_prefix_space_ = config_bool("add_prefix_space", false);
  SpecialTokenMap defaults;
  defaults.bos = SpecialToken{"<s>"};
  defaults.eos = SpecialToken{"</s>"};
  defaults.sep = SpecialToken{"</s>"};
  defaults.cls = SpecialToken{"<s>"};
  defaults.unk = SpecialToken{"<unk>"};
  defaults.pad = SpecialToken{"<pad>"};
  defaults.mask = SpecialToken{"<mask>"};
  init_special_tokens(std::move(defaults), &wrap_roberta_tokens);
  if (!special_tokens().cls || !special_tokens().sep) {
    throw UserError(dir.string() + ": the tokenizer needs a cls_token and a sep_token");
  }
}

std::vector<std::string> RobertaTokenizer::pre_tokenize(const std::string& utf8) {
  const std::u32string t = unicode::decode_utf8(utf8);
  const size_t n = t.size();
  std::vector<std::string> out;
  auto run = [&t, n](size_t j, bool (*pred)(char32_t)) {
    while (j < n && pred(t[j])) ++j;
    return j;
  };
  size_t i = 0;
  while (i < n) {
    size_t end = i;
    // The alternatives in the pattern's order; the first that matches at i wins.
    if (t[i] == '\'' && i + 1 < n) {
      char32_t a = t[i + 1], b = i + 2 < n ? t[i + 2] : 0;
      if (a == 's' || a == 't' || a == 'm' || a == 'd') {
        end = i + 2;
      } else if ((a == 'r' && b == 'e') || (a == 'v' && b == 'e') || (a == 'l' && b == 'l')) {
        end = i + 3;
      }
    }
    if (end == i) {
      // ` ?\p{L}+`, ` ?\p{N}+`, ` ?[^\s\p{L}\p{N}]+`: an optional ASCII space, then a run.
      for (auto pred : {&is_letter, &is_number, &is_other}) {
        size_t j = (t[i] == ' ' && i + 1 < n && pred(t[i + 1])) ? i + 1 : i;
        if (pred(t[j])) {
          end = run(j, pred);
          break;
        }
      }
    }
    if (end == i) {
      // `\s+(?!\S)`: a whitespace run, less its last character when a non-space follows;
      // else `\s+` (a single whitespace character before a non-space).
      size_t e = run(i, &is_space);
      if (e == n || e - i == 1) {
        end = e;
      } else {
        end = e - 1;
      }
    }
    out.push_back(unicode::encode_utf8(t.substr(i, end - i)));
    i = end;
  }
  return out;
}

std::vector<std::string> RobertaTokenizer::bpe(const std::string& token) const {
  // GPT2Tokenizer.bpe: repeatedly merge the adjacent pair of lowest rank, all its occurrences
  // left to right, until no adjacent pair has a rank.
  std::vector<std::string> word;
  for (char32_t c : unicode::decode_utf8(token)) {
    std::string s;
    unicode::append_utf8(c, &s);
    word.push_back(std::move(s));
  }
  while (word.size() > 1) {
    int best = INT_MAX;
    const std::pair<std::string, std::string>* best_pair = nullptr;
    for (size_t k = 0; k + 1 < word.size(); ++k) {
      auto it = ranks_.find({word[k], word[k + 1]});
      if (it != ranks_.end() && it->second < best) {
        best = it->second;
        best_pair = &it->first;
      }
    }
    if (!best_pair) break;
    std::vector<std::string> merged;
    for (size_t k = 0; k < word.size();) {
      if (k + 1 < word.size() && word[k] == best_pair->first && word[k + 1] == best_pair->second) {
        merged.push_back(word[k] + word[k + 1]);
        k += 2;
      } else {
        merged.push_back(word[k]);
        ++k;
      }
    }
    word = std::move(merged);
  }
  return word;
}

std::vector<std::string> RobertaTokenizer::tokenize_chunk(const std::string& text) const {
  std::vector<std::string> out;
  for (const auto& piece : pre_tokenize(text)) {
    std::string encoded;
    for (unsigned char b : piece) encoded += byte_encoder_[b];
    for (auto& t : bpe(encoded)) out.push_back(std::move(t));
  }
  return out;
}

std::optional<long long> RobertaTokenizer::vocab_id(const std::string& token) const {
  auto it = encoder_.find(token);
  if (it == encoder_.end()) return std::nullopt;
  return it->second;
}

std::string RobertaTokenizer::prepare_for_tokenization(const std::string& text) const {
  if (add_prefix_space_ && !text.empty() &&
      !unicode::is_python_space(unicode::decode_utf8(text).front())) {
    return " " + text;
  }
  return text;
}

Encoding RobertaTokenizer::build_pair(const std::vector<std::string>& a_tokens,
                                      const std::vector<long long>& a_ids,
                                      const std::vector<std::string>& b_tokens,
                                      const std::vector<long long>& b_ids) const {
  const std::string& cls = special_tokens().cls->content;
  const std::string& sep = special_tokens().sep->content;
  Encoding e;
  e.tokens.push_back(cls);
  e.tokens.insert(e.tokens.end(), a_tokens.begin(), a_tokens.end());
  e.tokens.push_back(sep);
  e.tokens.push_back(sep);
  e.tokens.insert(e.tokens.end(), b_tokens.begin(), b_tokens.end());
  e.tokens.push_back(sep);
  const long long cls_id = token_to_id(cls), sep_id = token_to_id(sep);
  e.input_ids.push_back(cls_id);
  e.input_ids.insert(e.input_ids.end(), a_ids.begin(), a_ids.end());
  e.input_ids.push_back(sep_id);
  e.input_ids.push_back(sep_id);
  e.input_ids.insert(e.input_ids.end(), b_ids.begin(), b_ids.end());
  e.input_ids.push_back(sep_id);
  // RoBERTa does not use token types: create_token_type_ids_from_sequences gives zeros.
  e.token_type_ids.assign(e.input_ids.size(), 0);
  return e;
}

}  // namespace cohex::model
