#include "model/classifier.h"

#include "core/error.h"

namespace cohex::model {

ClassifierConfig parse_classifier_config(const Json& config, const std::string& source) {
  if (!config.is_object()) throw UserError(source + ": expected a JSON object");
  ClassifierConfig c;
  c.raw = config;
  auto type = config.find("model_type");
  if (type == config.end() || !type->is_string()) {
    throw UserError(source + ": missing or non-string \"model_type\"");
  }
  c.model_type = type->get<std::string>();
  auto range = config.find("initializer_range");
  if (range != config.end() && !range->is_null()) {
    if (!range->is_number()) throw UserError(source + ": \"initializer_range\" must be a number");
    c.initializer_range = range->get<double>();
  }
  auto labels = config.find("id2label");
  if (labels != config.end() && !labels->is_null()) {
    // JSON keys are strings; PretrainedConfig turns them into ints. The ids must be 0..n-1.
    if (!labels->is_object() || labels->empty()) {
      throw UserError(source + ": \"id2label\" must be a non-empty object {\"0\": name, ...}");
    }
    c.id2label.assign(labels->size(), "");
    std::vector<bool> seen(labels->size(), false);
    for (auto it = labels->begin(); it != labels->end(); ++it) {
      size_t used = 0;
      long long id = -1;
      try {
        id = std::stoll(it.key(), &used);
      } catch (const std::exception&) {
        used = 0;
      }
      if (used != it.key().size() || id < 0 || id >= static_cast<long long>(labels->size()) ||
          seen[id]) {
        throw UserError(source + ": id2label key \"" + it.key() + "\" is not one of 0.." +
                        std::to_string(labels->size() - 1) + " (each once)");
      }
      if (!it.value().is_string()) {
        throw UserError(source + ": id2label[\"" + it.key() + "\"] must be a string");
      }
      seen[id] = true;
      c.id2label[id] = it.value().get<std::string>();
    }
  } else {
    long long n = 2;
    auto num = config.find("num_labels");
    if (num != config.end() && !num->is_null()) {
      if (!num->is_number_integer() || num->get<long long>() < 1) {
        throw UserError(source + ": \"num_labels\" must be a positive integer");
      }
      n = num->get<long long>();
    }
    for (long long i = 0; i < n; ++i) c.id2label.push_back("LABEL_" + std::to_string(i));
  }
  return c;
}

std::vector<Coherence> coherence_labels(const ClassifierConfig& config) {
  std::vector<Coherence> out;
  for (size_t i = 0; i < config.id2label.size(); ++i) {
    auto c = coherence_from_label_name(config.id2label[i]);
    if (!c) {
      throw UserError("model label " + std::to_string(i) + " \"" + config.id2label[i] +
                      "\" (config.json id2label) cannot be mapped to a coherence label: "
                      "expected entailment, neutral, contradiction or E, N, C");
    }
    out.push_back(*c);
  }
  return out;
}

}  // namespace cohex::model
