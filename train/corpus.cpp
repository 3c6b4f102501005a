#include "train/corpus.h"

#include <fmt/format.h>

#include <algorithm>
#include <set>

#include "core/error.h"
#include "core/file_util.h"
#include "core/json_fields.h"
#include "core/output_dir.h"
#include "core/paths.h"
#include "core/progress.h"
#include "data/pairs.h"
#include "model/deberta_v3_vocab.h"

namespace cohex::train {
namespace fs = std::filesystem;

namespace {

bool ends_with(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() &&
         s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

bool only_space(const std::string& s) {
  return std::all_of(s.begin(), s.end(), [](unsigned char c) { return std::isspace(c) != 0; });
}

void read_jsonl(const std::string& path, std::vector<CorpusText>* out) {
  const std::vector<std::string> lines = split_lines(read_file(path));
  for (size_t i = 0; i < lines.size(); ++i) {
    if (only_space(lines[i])) continue;
    const std::string where = fmt::format("{}:{}", path, i + 1);
    Json record = parse_json(lines[i], where);
    if (!record.is_object()) throw UserError(where + ": expected a JSON object per line");
    JsonFields f(record, where);
    CorpusText t;
    f.require("text", &t.text);
    f.get("text_pair", &t.text_pair);
    f.finish();
    t.source = where;
    out->push_back(std::move(t));
  }
}

void read_pairs(const std::string& path,
                const std::set<std::string>& excluded,
                std::vector<CorpusText>* out) {
  const std::vector<PairRecord> pairs = data::read_pairs_file(path);
  for (size_t i = 0; i < pairs.size(); ++i) {
    const PairRecord& p = pairs[i];
    const std::string where = fmt::format("{}: record {} ({})", path, i + 1, p.task_id);
    if (excluded.count(p.task_type) > 0) {
      throw UserError(fmt::format(
          "{}: task type \"{}\" is held out (unseen) and must not be in pre-training data; "
          "remove it or change corpus.exclude_task_types",
          where, p.task_type));
    }
    out->push_back(CorpusText{p.premise, p.hypothesis, p.task_type, where});
  }
}

void read_text(const std::string& path, std::vector<CorpusText>* out) {
  const std::vector<std::string> lines = split_lines(read_file(path));
  for (size_t i = 0; i < lines.size(); ++i) {
    if (only_space(lines[i])) continue;
    out->push_back(CorpusText{lines[i], "", "", fmt::format("{}:{}", path, i + 1)});
  }
}

}  // namespace

std::vector<CorpusText> read_corpus(const std::vector<std::string>& files,
                                    const std::vector<std::string>& excluded_task_types) {
  const std::set<std::string> excluded(excluded_task_types.begin(), excluded_task_types.end());
  std::vector<CorpusText> out;
  for (const std::string& path : files) {
    if (!fs::is_regular_file(path)) throw UserError(path + ": corpus file not found");
    if (ends_with(path, ".jsonl")) {
      read_jsonl(path, &out);
    } else if (ends_with(path, ".json") || ends_with(path, ".csv") || ends_with(path, ".tsv")) {
      read_pairs(path, excluded, &out);
    } else {
      read_text(path, &out);
    }
  }
  return out;
}

int64_t TokenizedCorpus::length(int64_t row) const {
  return offsets_[static_cast<size_t>(row) + 1] - offsets_[static_cast<size_t>(row)];
}

std::vector<int64_t> TokenizedCorpus::lengths() const {
  std::vector<int64_t> out(static_cast<size_t>(size()));
  for (int64_t i = 0; i < size(); ++i) out[static_cast<size_t>(i)] = length(i);
  return out;
}

void TokenizedCorpus::add(const std::vector<int64_t>& ids,
                          const std::vector<int64_t>& segments,
                          const std::vector<bool>& maskable,
                          const std::vector<bool>& word_start) {
  for (size_t i = 0; i < ids.size(); ++i) {
    ids_.push_back(static_cast<int32_t>(ids[i]));
    segments_.push_back(static_cast<int8_t>(i < segments.size() ? segments[i] : 0));
    flags_.push_back(static_cast<uint8_t>((maskable[i] ? 1 : 0) | (word_start[i] ? 2 : 0)));
  }
  offsets_.push_back(static_cast<int64_t>(ids_.size()));
}

TokenizedCorpus::Batch TokenizedCorpus::batch(const std::vector<int64_t>& rows,
                                              int64_t pad_id,
                                              bool with_token_types) const {
  int64_t seq = 0;
  for (int64_t r : rows) seq = std::max(seq, length(r));
  const auto b = static_cast<int64_t>(rows.size());
  torch::Tensor ids = torch::full({b, seq}, pad_id, torch::kInt64);
  torch::Tensor mask = torch::zeros({b, seq}, torch::kInt64);
  torch::Tensor types = torch::zeros({b, seq}, torch::kInt64);
  torch::Tensor maskable = torch::zeros({b, seq}, torch::kBool);
  torch::Tensor word = torch::full({b, seq}, -1, torch::kInt64);
  auto ids_a = ids.accessor<int64_t, 2>();
  auto mask_a = mask.accessor<int64_t, 2>();
  auto types_a = types.accessor<int64_t, 2>();
  auto maskable_a = maskable.accessor<bool, 2>();
  auto word_a = word.accessor<int64_t, 2>();
  for (int64_t i = 0; i < b; ++i) {
    const int64_t begin = offsets_[static_cast<size_t>(rows[static_cast<size_t>(i)])];
    const int64_t n = length(rows[static_cast<size_t>(i)]);
    int64_t words = -1;
    for (int64_t j = 0; j < n; ++j) {
      const auto k = static_cast<size_t>(begin + j);
      ids_a[i][j] = ids_[k];
      mask_a[i][j] = 1;
      types_a[i][j] = segments_[k];
      if (flags_[k] & 1) {
        if ((flags_[k] & 2) || words < 0) ++words;
        maskable_a[i][j] = true;
        word_a[i][j] = words;
      }
    }
  }
  Batch out;
  out.inputs.input_ids = ids;
  out.inputs.attention_mask = mask;
  if (with_token_types) out.inputs.token_type_ids = types;
  out.maskable = maskable;
  out.word_index = word;
  return out;
}

TokenizedCorpus tokenize_corpus(const std::vector<CorpusText>& texts,
                                const model::PretrainedTokenizer& tokenizer,
                                int max_length) {
  // Hugging Face's DataCollatorForLanguageModeling never masks a special token
  // (get_special_tokens_mask(already_has_special_tokens=True) marks every special id).
  std::set<long long> special;
  for (const model::SpecialToken& t : tokenizer.special_tokens().all()) {
    special.insert(tokenizer.token_to_id(t.content));
  }
  const auto& specials = tokenizer.special_tokens();
  if (!specials.cls || !specials.sep) {
    throw UserError("the tokenizer has no [CLS]/[SEP] tokens; pre-training needs DeBERTa's layout");
  }
  const long long cls = tokenizer.token_to_id(specials.cls->content);
  const long long sep = tokenizer.token_to_id(specials.sep->content);
  static const std::string kWordStart = "\xe2\x96\x81";  // SentencePiece's "▁"
  TokenizedCorpus corpus;
  Progress progress("tokenize", static_cast<long long>(texts.size()));
  std::vector<int64_t> ids, segments;
  std::vector<bool> maskable, word_start;
  std::vector<std::string> tokens;
  for (size_t i = 0; i < texts.size(); ++i) {
    const CorpusText& t = texts[i];
    ids.clear();
    segments.clear();
    tokens.clear();
    if (!t.text_pair.empty()) {
      model::Encoding e = tokenizer.encode_pair(t.text, t.text_pair, max_length);
      ids.assign(e.input_ids.begin(), e.input_ids.end());
      segments.assign(e.token_type_ids.begin(), e.token_type_ids.end());
      tokens = std::move(e.tokens);
    } else {
      // encode(text): [CLS] A [SEP], A truncated from the end to fit.
      std::vector<std::string> pieces = tokenizer.tokenize(t.text);
      if (max_length > 0 && static_cast<int>(pieces.size()) > max_length - 2) {
        pieces.resize(static_cast<size_t>(std::max(0, max_length - 2)));
      }
      tokens.push_back(specials.cls->content);
      ids.push_back(cls);
      for (const std::string& p : pieces) {
        tokens.push_back(p);
        ids.push_back(tokenizer.token_to_id(p));
      }
      tokens.push_back(specials.sep->content);
      ids.push_back(sep);
      segments.assign(ids.size(), 0);
    }
    maskable.assign(ids.size(), false);
    word_start.assign(ids.size(), false);
    for (size_t j = 0; j < ids.size(); ++j) {
      maskable[j] = special.count(ids[j]) == 0;
      const bool after_special = j == 0 || special.count(ids[j - 1]) > 0;
      word_start[j] = maskable[j] && (after_special || tokens[j].rfind(kWordStart, 0) == 0);
    }
    corpus.add(ids, segments, maskable, word_start);
    if (i % 1024 == 0) progress.update(static_cast<long long>(i));
  }
  progress.update(static_cast<long long>(texts.size()));
  progress.finish(fmt::format("{} examples, {} tokens", corpus.size(), corpus.tokens()));
  return corpus;
}

VocabResult build_vocabulary(const VocabOptions& options) {
  OutputDirRule rule;
  rule.command = "vocab";
  rule.force = options.force;
  rule.inputs = options.inputs;
  if (!options.architecture.empty()) rule.inputs.push_back(options.architecture);
  check_output_dir(options.out, rule);
  Json arch;
  if (!options.architecture.empty()) {
    arch = read_json_file(options.architecture);
    if (!arch.is_object()) throw UserError(options.architecture + ": expected a JSON object");
  }
  std::vector<std::string> inputs;
  for (const std::string& in : options.inputs) inputs.push_back(resolve_coexp_path(in, "--input"));
  std::vector<std::string> sentences;
  for (const CorpusText& t : read_corpus(inputs, options.excluded_task_types)) {
    sentences.push_back(t.text);
    if (!t.text_pair.empty()) sentences.push_back(t.text_pair);
  }
  model::DebertaV3VocabOptions vo;
  vo.vocab_size = options.vocab_size;
  VocabResult result;
  write_output_dir(options.out, rule, [&](const fs::path& tmp) {
    Progress progress("vocabulary", 1);
    model::DebertaV3Vocab vocab = model::train_deberta_v3_vocab(sentences, tmp, vo);
    progress.update(1);
    progress.finish(fmt::format("{} pieces from {} sentences", vocab.pieces, vocab.sentences));
    result.pieces = vocab.pieces;
    result.size = vocab.size;
    result.sentences = vocab.sentences;
    if (!arch.is_null()) {
      arch["vocab_size"] = vocab.size;
      write_file_atomic(tmp / "config.json", arch.dump(2) + "\n");
    }
  });
  return result;
}

}  // namespace cohex::train
