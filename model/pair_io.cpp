#include "model/pair_io.h"

#include <stdexcept>

#include "core/error.h"
#include "core/file_kind.h"
#include "core/file_util.h"
#include "core/json_fields.h"
#include "core/pair_record.h"

namespace cohex::model {

std::vector<TextPair> pair_rows_of(const std::vector<PairRecord>& records) {
  std::vector<TextPair> rows;
  rows.reserve(records.size());
  for (const PairRecord& r : records) {
    rows.push_back({r.premise, r.hypothesis, r.task_id, r.premise_type});
  }
  return rows;
}

std::vector<TextPair> read_pair_rows(const std::filesystem::path& path, const std::string& role) {
  check_exists(path.string(), role);
  return parse_pair_rows(read_file(path), path.string(), role);
}

std::vector<TextPair> parse_pair_rows(const std::string& text,
                                      const std::string& source,
                                      const std::string& role) {
  const FileKind kind = sniff_file_kind(text);
  switch (kind) {
    case FileKind::kTripletsArray:
    case FileKind::kTripletsLines:
    case FileKind::kEpisodes:
    case FileKind::kPredictions:
    case FileKind::kEvalReport:
    case FileKind::kGeneratorConfig:
    case FileKind::kJsonOther:
    case FileKind::kCsv:
      // Triplets are read by the caller through datagen's pairs reader (is_triplets_kind).
      throw UserError(wrong_kind_message(source, kind, role, kExpectedTextPairs));
    default:
      break;
  }
  std::vector<TextPair> pairs;
  // A UTF-8 byte-order mark (as Windows editors write one) is skipped here and by both readers.
  if (first_content_char(text) == '{') {
    for_each_json_line(text, source, [&](const Json& record, const std::string& where) {
      TextPair pair;
      std::string* fields[2] = {&pair.premise, &pair.hypothesis};
      const char* names[2] = {"premise", "hypothesis"};
      for (int k = 0; k < 2; ++k) {
        auto it = record.find(names[k]);
        if (it == record.end() || !it->is_string()) {
          throw UserError(where + ": field \"" + names[k] + "\" missing or not a string");
        }
        *fields[k] = it->get<std::string>();
      }
      for (auto [name, field] :
           {std::pair{"task_id", &pair.task_id}, std::pair{"premise_type", &pair.premise_type}}) {
        auto it = record.find(name);
        if (it != record.end() && it->is_string()) *field = it->get<std::string>();
      }
      pairs.push_back(std::move(pair));
    });
    return pairs;
  }
  // A two-column premise/hypothesis TSV (unlabelled pairs), else the authors' six columns.
  TextPairRows two = parse_two_column_tsv(text, source);
  if (two.matched) {
    for (auto& [premise, hypothesis] : two.pairs) {
      pairs.push_back({std::move(premise), std::move(hypothesis), "", ""});
    }
    return pairs;
  }
  for (auto& r : parse_pairs_tsv(text, source)) {
    pairs.push_back({std::move(r.premise), std::move(r.hypothesis), std::move(r.task_id),
                     std::move(r.premise_type)});
  }
  return pairs;
}

std::vector<std::pair<std::string, std::string>> read_text_pairs(
    const std::filesystem::path& path) {
  std::vector<std::pair<std::string, std::string>> pairs;
  for (auto& r : read_pair_rows(path)) {
    pairs.emplace_back(std::move(r.premise), std::move(r.hypothesis));
  }
  return pairs;
}

std::string encoding_jsonl(const Encoding& e) {
  OrderedJson j;
  j["tokens"] = e.tokens;
  j["input_ids"] = e.input_ids;
  j["token_type_ids"] = e.token_type_ids;
  return j.dump(-1, ' ', false, OrderedJson::error_handler_t::replace) + "\n";
}

std::vector<std::string> prediction_keys(const ClassifierConfig& config) {
  try {
    std::vector<std::string> keys;
    for (Coherence c : coherence_labels(config)) keys.push_back(to_string(c));
    return keys;
  } catch (const UserError&) {
    return config.id2label;  // labels without coherence names keep their own
  }
}

OrderedJson prediction_json(const Prediction& p,
                            const std::vector<std::string>& keys,
                            const TextPair* row) {
  if (keys.size() != p.probs.size()) {
    throw std::logic_error("prediction_jsonl: " + std::to_string(keys.size()) + " keys for " +
                           std::to_string(p.probs.size()) + " outputs");
  }
  OrderedJson j;
  if (row != nullptr && !row->task_id.empty()) j["task_id"] = row->task_id;
  if (row != nullptr && !row->premise_type.empty()) j["premise_type"] = row->premise_type;
  j["label"] = keys[static_cast<size_t>(p.label_index)];
  OrderedJson probs = OrderedJson::object();
  for (size_t k = 0; k < keys.size(); ++k) probs[keys[k]] = p.probs[k];
  j["probs"] = probs;
  j["logits"] = p.logits;
  j["model_label"] = p.label;
  return j;
}

std::string prediction_jsonl(const Prediction& p,
                             const std::vector<std::string>& keys,
                             const TextPair* row) {
  return prediction_json(p, keys, row).dump(-1, ' ', false, OrderedJson::error_handler_t::replace) +
         "\n";
}

std::string tokenize_pairs_jsonl(const Tokenizer& tokenizer,
                                 const std::vector<std::pair<std::string, std::string>>& pairs,
                                 int max_length) {
  if (max_length < 0) throw UserError("max length must be 0 (none) or positive");
  std::string out;
  for (const auto& [premise, hypothesis] : pairs) {
    out += encoding_jsonl(tokenizer.encode_pair(premise, hypothesis, max_length));
  }
  return out;
}

std::string predictions_jsonl(const std::vector<Prediction>& predictions,
                              const std::vector<std::string>& keys,
                              const std::vector<TextPair>& rows) {
  if (!rows.empty() && rows.size() != predictions.size()) {
    throw std::logic_error("predictions_jsonl: rows and predictions differ in size");
  }
  std::string out;
  for (size_t i = 0; i < predictions.size(); ++i) {
    out += prediction_jsonl(predictions[i], keys, rows.empty() ? nullptr : &rows[i]);
  }
  return out;
}

}  // namespace cohex::model
