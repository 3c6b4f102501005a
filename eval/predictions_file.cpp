#include "eval/predictions_file.h"

#include <stdexcept>

#include "core/error.h"
#include "core/file_kind.h"
#include "core/file_util.h"
#include "core/json_fields.h"

namespace cohex::eval {

namespace {

bool is_blank(const std::string& s) { return s.find_first_not_of(" \t") == std::string::npos; }

}  // namespace

std::vector<Coherence> parse_predictions_jsonl(const std::string& text,
                                               const std::string& source,
                                               const std::vector<PairRecord>& data) {
  std::vector<std::string> lines = split_lines(text);
  while (!lines.empty() && is_blank(lines.back())) lines.pop_back();

  std::vector<Coherence> predictions;
  predictions.reserve(lines.size());
  for (size_t i = 0; i < lines.size(); ++i) {
    std::string where = source + ": line " + std::to_string(i + 1);
    if (i >= data.size()) {
      throw UserError(where + ": extra prediction (the data has only " +
                      std::to_string(data.size()) + " rows)");
    }
    if (is_blank(lines[i])) {
      throw UserError(where + ": empty line, expected a JSON object for data row " +
                      std::to_string(i + 1));
    }
    Json obj = parse_json(lines[i], where);
    if (!obj.is_object()) throw UserError(where + ": expected a JSON object");
    const PairRecord& row = data[i];
    JsonFields f(obj, where);
    std::string label;
    std::optional<std::string> task_id, premise_type;
    Json ignored;
    f.require("label", &label);
    std::string value;
    if (obj.contains("task_id")) {
      f.require("task_id", &value);
      task_id = value;
    }
    if (obj.contains("premise_type")) {
      f.require("premise_type", &value);
      premise_type = value;
    }
    // What `cohex predict` writes beside the label (the one predictions format, so that predict's
    // output reads back here).
    f.get("probs", &ignored);
    f.get("logits", &ignored);
    f.get("model_label", &ignored);
    f.get("rule_read", &ignored);    // `cohex rules`: whether the text was read
    f.get("rule_reason", &ignored);  // and what decided its label
    // `cohex eval --rules-first`: the label the rule checker's replaced.
    f.get("fallback_label", &ignored);
    f.finish();
    auto c = parse_coherence(label);
    if (!c) {
      throw UserError(where + ": field \"label\" must be one of E, N, C, got \"" + label + "\"");
    }
    if (task_id && *task_id != row.task_id) {
      throw UserError(where + ": task_id \"" + *task_id + "\" does not match data row " +
                      std::to_string(i + 1) + " (task_id \"" + row.task_id + "\")");
    }
    if (premise_type && *premise_type != row.premise_type) {
      throw UserError(where + ": premise_type \"" + *premise_type + "\" does not match data row " +
                      std::to_string(i + 1) + " (task_id \"" + row.task_id + "\", premise_type \"" +
                      row.premise_type + "\")");
    }
    predictions.push_back(*c);
  }
  if (predictions.size() < data.size()) {
    throw UserError(source + ": line " + std::to_string(predictions.size() + 1) +
                    ": missing (the file has " + std::to_string(predictions.size()) +
                    " predictions but the data has " + std::to_string(data.size()) + " rows)");
  }
  return predictions;
}

std::vector<Coherence> read_predictions_jsonl(const std::string& path,
                                              const std::vector<PairRecord>& data,
                                              const std::string& role) {
  check_exists(path, role);
  const std::string text = read_file(path);
  const FileKind kind = sniff_file_kind(text);
  // Predictions, or text that only the predictions parser can say more about (an empty file,
  // a malformed line, a record with other keys), whose messages name the line.
  const bool lines = kind == FileKind::kPredictions || kind == FileKind::kJsonLinesOther ||
                     kind == FileKind::kEmpty ||
                     (kind == FileKind::kJsonMalformed && first_content_char(text) == '{');
  if (!lines) throw UserError(wrong_kind_message(path, kind, role, kExpectedPredictions));
  return parse_predictions_jsonl(text, path, data);
}

std::string format_predictions_jsonl(const std::vector<PairRecord>& data,
                                     const std::vector<PredictionRow>& predictions) {
  if (data.size() != predictions.size()) {
    throw std::invalid_argument("format_predictions_jsonl: data and predictions differ in size");
  }
  std::string out;
  for (size_t i = 0; i < data.size(); ++i) {
    OrderedJson line;
    line["task_id"] = data[i].task_id;
    line["premise_type"] = data[i].premise_type;
    line["label"] = to_string(predictions[i].label);
    if (predictions[i].probs) {
      const auto& p = *predictions[i].probs;
      line["probs"] = {{"C", p[0]}, {"E", p[1]}, {"N", p[2]}};
    }
    if (const auto& rule = predictions[i].rule) {
      line["rule_read"] = rule->read;
      line["rule_reason"] = rule->reason;
      line["fallback_label"] = to_string(rule->fallback);
    }
    out += line.dump() + "\n";
  }
  return out;
}

}  // namespace cohex::eval
