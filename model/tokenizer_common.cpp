#include "model/tokenizer_common.h"

#include <algorithm>
#include <utility>

#include "core/error.h"
#include "core/file_util.h"
#include "model/unicode.h"

namespace cohex::model {
namespace fs = std::filesystem;

namespace {

// The named special-token attributes, in Hugging Face's SPECIAL_TOKENS_ATTRIBUTES order.
using Slot = std::optional<SpecialToken> SpecialTokenMap::*;
const std::pair<const char*, Slot> kSlots[] = {
    {"bos_token", &SpecialTokenMap::bos},   {"eos_token", &SpecialTokenMap::eos},
    {"unk_token", &SpecialTokenMap::unk},   {"sep_token", &SpecialTokenMap::sep},
    {"pad_token", &SpecialTokenMap::pad},   {"cls_token", &SpecialTokenMap::cls},
    {"mask_token", &SpecialTokenMap::mask},
};

// Sets the special tokens named in a tokenizer file (tokenizer_config.json or
// special_tokens_map.json); null unsets, as passing None to the tokenizer does.
void apply_special_tokens(const Json& doc, const std::string& file, SpecialTokenMap* map) {
  for (const auto& [key, slot] : kSlots) {
    auto it = doc.find(key);
    if (it == doc.end()) continue;
    if (it->is_null()) {
      (map->*slot).reset();
    } else {
      map->*slot = parse_special_token(*it, file + ": " + key);
    }
  }
  auto it = doc.find("additional_special_tokens");
  if (it != doc.end() && !it->is_null()) {
    if (!it->is_array()) {
      throw UserError(file + ": additional_special_tokens: expected a list of tokens");
    }
    map->additional.clear();
    for (const auto& v : *it) {
      map->additional.push_back(parse_special_token(v, file + ": additional_special_tokens"));
    }
  }
}

// Python's str.lstrip() / str.rstrip() with no argument.
std::string strip_left(const std::string& s) {
  std::u32string u = unicode::decode_utf8(s);
  size_t i = 0;
  while (i < u.size() && unicode::is_python_space(u[i])) ++i;
  return unicode::encode_utf8(u.substr(i));
}

std::string strip_right(const std::string& s) {
  std::u32string u = unicode::decode_utf8(s);
  size_t n = u.size();
  while (n > 0 && unicode::is_python_space(u[n - 1])) --n;
  return unicode::encode_utf8(u.substr(0, n));
}

// Length of the UTF-8 sequence starting with byte `b` (1 for a stray continuation byte).
size_t utf8_length(unsigned char b) {
  if (b >= 0xF0) return 4;
  if (b >= 0xE0) return 3;
  if (b >= 0xC0) return 2;
  return 1;
}

}  // namespace

SpecialToken parse_special_token(const Json& value, const std::string& where) {
  SpecialToken t;
  if (value.is_string()) {
    t.content = value.get<std::string>();
    return t;
  }
  if (!value.is_object() || !value.contains("content") || !value["content"].is_string()) {
    throw UserError(where + ": expected a token string or an AddedToken object with \"content\"");
  }
  t.content = value["content"].get<std::string>();
  t.added_token = true;
  for (auto [key, flag] :
       {std::pair<const char*, bool*>{"lstrip", &t.lstrip}, {"rstrip", &t.rstrip}}) {
    auto it = value.find(key);
    if (it == value.end() || it->is_null()) continue;
    if (!it->is_boolean()) throw UserError(where + ": \"" + key + "\" must be true or false");
    *flag = it->get<bool>();
  }
  return t;
}

std::vector<SpecialToken> SpecialTokenMap::all() const {
  std::vector<SpecialToken> out;
  auto add = [&out](const SpecialToken& t) {
    for (const auto& o : out) {
      if (o.content == t.content) return;
    }
    out.push_back(t);
  };
  for (const auto& [key, slot] : kSlots) {
    if (this->*slot) add(*(this->*slot));
  }
  for (const auto& t : additional) add(t);
  return out;
}

PretrainedTokenizer::PretrainedTokenizer(const fs::path& dir) : dir_(dir) {
  if (fs::exists(dir / "tokenizer_config.json")) {
    config_ = parse_json(read_and_keep("tokenizer_config.json"),
                         (dir / "tokenizer_config.json").string());
    if (!config_.is_object()) {
      throw UserError((dir / "tokenizer_config.json").string() + ": expected a JSON object");
    }
  }
}

void PretrainedTokenizer::keep_file(const std::string& name, std::string bytes) {
  files_[name] = std::move(bytes);
}

std::string PretrainedTokenizer::read_and_keep(const std::string& name) {
  std::string bytes = read_file(dir_ / name);
  files_[name] = bytes;
  return bytes;
}

bool PretrainedTokenizer::config_bool(const std::string& key, bool fallback) const {
  auto it = config_.find(key);
  if (it == config_.end() || it->is_null()) return fallback;
  if (!it->is_boolean()) {
    throw UserError((dir_ / "tokenizer_config.json").string() + ": \"" + key +
                    "\" must be true or false");
  }
  return it->get<bool>();
}

void PretrainedTokenizer::init_special_tokens(SpecialTokenMap defaults,
                                              void (*wrap)(SpecialTokenMap*)) {
  // transformers 4.27 PreTrainedTokenizerBase._from_pretrained: the class defaults, overridden
  // by tokenizer_config.json (passed to __init__), then by special_tokens_map.json (setattr).
  special_ = std::move(defaults);
  apply_special_tokens(config_, (dir_ / "tokenizer_config.json").string(), &special_);
  if (wrap) wrap(&special_);
  fs::path map_path = dir_ / "special_tokens_map.json";
  if (fs::exists(map_path)) {
    Json map = parse_json(read_and_keep("special_tokens_map.json"), map_path.string());
    if (!map.is_object()) throw UserError(map_path.string() + ": expected a JSON object");
    apply_special_tokens(map, map_path.string(), &special_);
  }
  if (!special_.unk) throw UserError(dir_.string() + ": the tokenizer has no unk_token");
  auto unk = vocab_id(special_.unk->content);
  if (!unk) {
    throw UserError(dir_.string() + ": the vocabulary lacks the unknown token \"" +
                    special_.unk->content + "\"");
  }
  unk_id_ = *unk;

  std::vector<SpecialToken> all = special_.all();
  std::vector<SpecialToken> no_split = all;
  auto is_special = [&all](const std::string& s) {
    return std::any_of(all.begin(), all.end(), [&s](const auto& t) { return t.content == s; });
  };
  // added_tokens.json: {token: id}, ids continuing the vocabulary in order.
  fs::path added_path = dir_ / "added_tokens.json";
  if (fs::exists(added_path)) {
    Json added = parse_json(read_and_keep("added_tokens.json"), added_path.string());
    if (!added.is_object()) throw UserError(added_path.string() + ": expected a JSON object");
    std::vector<std::pair<long long, std::string>> by_id;
    for (auto it = added.begin(); it != added.end(); ++it) {
      if (!it.value().is_number_integer()) {
        throw UserError(added_path.string() + ": \"" + it.key() + "\": expected an integer id");
      }
      by_id.emplace_back(it.value().get<long long>(), it.key());
    }
    std::sort(by_id.begin(), by_id.end());
    for (const auto& [id, token] : by_id) {
      if (id != size()) {
        throw UserError(added_path.string() + ": \"" + token + "\" has id " + std::to_string(id) +
                        " but the next free id is " + std::to_string(size()));
      }
      std::string content = token;
      if (lower_case_ && !is_special(token)) {
        content = unicode::encode_utf8(unicode::to_lower(unicode::decode_utf8(token)));
      }
      if (content != special_.unk->content && token_to_id(content) == unk_id_) {
        added_ids_[content] = size();
      }
      if (!is_special(content)) no_split.push_back(SpecialToken{content});
    }
  }
  // sanitize_special_tokens: special tokens missing from the vocabulary get the next ids.
  for (const auto& t : all) {
    if (t.content != special_.unk->content && token_to_id(t.content) == unk_id_) {
      added_ids_[t.content] = size();
    }
  }
  std::sort(no_split.begin(), no_split.end(),
            [](const auto& x, const auto& y) { return x.content < y.content; });
  no_split_.clear();
  for (auto& t : no_split) {
    if (t.content.empty()) continue;
    if (no_split_.empty() || no_split_.back().content != t.content) no_split_.push_back(t);
  }
}

long long PretrainedTokenizer::token_to_id(const std::string& token) const {
  auto it = added_ids_.find(token);
  if (it != added_ids_.end()) return it->second;
  auto id = vocab_id(token);
  return id ? *id : unk_id_;
}

long long PretrainedTokenizer::pad_id() const {
  // Hugging Face pads with pad_token_id; a tokenizer without a pad token cannot pad batches.
  if (!special_.pad) throw UserError(dir_.string() + ": the tokenizer has no pad_token");
  return token_to_id(special_.pad->content);
}

std::vector<std::string> PretrainedTokenizer::tokenize(const std::string& raw) const {
  std::string text = prepare_for_tokenization(raw);
  // Finds the first no-split token (in sorted order) at byte i; for the lower-casing regex,
  // `(tok1|tok2|...)|(.+?)`, which keeps the first alternative that matches.
  auto first_at = [this, &text](size_t i) -> const SpecialToken* {
    for (const auto& t : no_split_) {
      if (text.compare(i, t.content.size(), t.content) == 0) return &t;
    }
    return nullptr;
  };
  if (lower_case_) {
    std::string lowered;
    size_t i = 0;
    while (i < text.size()) {
      if (const SpecialToken* t = first_at(i)) {
        lowered += t->content;
        i += t->content.size();
        continue;
      }
      size_t n = std::min(utf8_length(static_cast<unsigned char>(text[i])), text.size() - i);
      lowered += unicode::encode_utf8(unicode::to_lower(unicode::decode_utf8(text.substr(i, n))));
      i += n;
    }
    text = std::move(lowered);
  }

  // Trie.split: cut at the leftmost occurrence of a no-split token, the longest one there.
  struct Piece {
    std::string text;
    const SpecialToken* token;  // null for ordinary text
  };
  std::vector<Piece> pieces;
  size_t start = 0, i = 0;
  while (i < text.size()) {
    const SpecialToken* best = nullptr;
    for (const auto& t : no_split_) {
      if ((!best || t.content.size() > best->content.size()) &&
          text.compare(i, t.content.size(), t.content) == 0) {
        best = &t;
      }
    }
    if (!best) {
      ++i;
      continue;
    }
    if (i > start) pieces.push_back({text.substr(start, i - start), nullptr});
    pieces.push_back({best->content, best});
    i += best->content.size();
    start = i;
  }
  if (start < text.size()) pieces.push_back({text.substr(start), nullptr});

  // Whitespace next to a token: a plain-string token strips both sides, an AddedToken only
  // where lstrip / rstrip say (PreTrainedTokenizer.tokenize).
  for (size_t k = 0; k < pieces.size(); ++k) {
    const SpecialToken* t = pieces[k].token;
    if (!t) continue;
    bool strip_right_side = !t->added_token || t->rstrip;
    bool strip_left_side = !t->added_token || t->lstrip;
    if (strip_right_side && k + 1 < pieces.size() && !pieces[k + 1].token) {
      pieces[k + 1].text = strip_left(pieces[k + 1].text);
    }
    if (strip_left_side && k > 0 && !pieces[k - 1].token) {
      pieces[k - 1].text = strip_right(pieces[k - 1].text);
    }
  }
  std::vector<std::string> tokens;
  for (const auto& p : pieces) {
    if (p.text.empty()) continue;
    if (p.token) {
      tokens.push_back(p.text);
    } else {
      for (auto& tok : tokenize_chunk(p.text)) tokens.push_back(std::move(tok));
    }
  }
  return tokens;
}

Encoding PretrainedTokenizer::encode_pair(const std::string& first,
                                          const std::string& second,
                                          int max_length) const {
  std::vector<std::string> a_tokens = tokenize(first), b_tokens = tokenize(second);
  std::vector<int> a_ids, b_ids;
  for (const auto& t : a_tokens) a_ids.push_back(static_cast<int>(token_to_id(t)));
  for (const auto& t : b_tokens) b_ids.push_back(static_cast<int>(token_to_id(t)));
  if (max_length > 0) {
    // prepare_for_model: truncate only the text, so that the specials fit in max_length.
    truncate_longest_first(&a_ids, &b_ids, max_length - num_special_tokens_pair());
    a_tokens.resize(a_ids.size());
    b_tokens.resize(b_ids.size());
  }
  return build_pair(a_tokens, std::vector<long long>(a_ids.begin(), a_ids.end()), b_tokens,
                    std::vector<long long>(b_ids.begin(), b_ids.end()));
}

void PretrainedTokenizer::save(const fs::path& dir) const {
  for (const auto& [name, bytes] : files_) write_file_atomic(dir / name, bytes);
}

Encoding PretrainedTokenizer::cls_sep_pair(const std::vector<std::string>& a_tokens,
                                           const std::vector<long long>& a_ids,
                                           const std::vector<std::string>& b_tokens,
                                           const std::vector<long long>& b_ids) const {
  const std::string& cls = special_tokens().cls->content;
  const std::string& sep = special_tokens().sep->content;
  Encoding e;
  e.tokens.push_back(cls);
  e.tokens.insert(e.tokens.end(), a_tokens.begin(), a_tokens.end());
  e.tokens.push_back(sep);
  e.tokens.insert(e.tokens.end(), b_tokens.begin(), b_tokens.end());
  e.tokens.push_back(sep);
  e.input_ids.push_back(token_to_id(cls));
  e.input_ids.insert(e.input_ids.end(), a_ids.begin(), a_ids.end());
  e.input_ids.push_back(token_to_id(sep));
  e.input_ids.insert(e.input_ids.end(), b_ids.begin(), b_ids.end());
  e.input_ids.push_back(token_to_id(sep));
  e.token_type_ids.assign(a_ids.size() + 2, 0);
  e.token_type_ids.resize(e.input_ids.size(), 1);
  return e;
}

}  // namespace cohex::model
