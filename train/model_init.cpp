#include "train/model_init.h"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "core/error.h"
#include "core/file_util.h"
#include "model/auto.h"

namespace cohex::train {
namespace fs = std::filesystem;

const std::vector<std::string> kFreshHeadLabels = {"entailment", "neutral", "contradiction"};

namespace {

// The tensors of the output projection (the layer whose rows are the labels), by architecture:
// DeBERTa-v2 and BERT `classifier.{weight,bias}`, RoBERTa `classifier.out_proj.{weight,bias}`.
const std::vector<std::string> kOutputLayerKeys = {"classifier.weight", "classifier.bias",
                                                   "classifier.out_proj.weight",
                                                   "classifier.out_proj.bias"};

std::vector<std::string> id2label_names(const Json& config, const std::string& source) {
  std::vector<std::string> names;
  auto it = config.find("id2label");
  if (it == config.end() || it->is_null()) return names;
  if (!it->is_object()) {
    throw UserError(source + ": key \"id2label\" must be an object of index → name");
  }
  names.resize(it->size());
  for (auto kv = it->begin(); kv != it->end(); ++kv) {
    size_t idx = 0;
    try {
      size_t used = 0;
      idx = std::stoul(kv.key(), &used);
      if (used != kv.key().size()) throw std::invalid_argument("index");
    } catch (const std::exception&) {
      throw UserError(source + ": id2label key \"" + kv.key() + "\" is not an index");
    }
    if (idx >= names.size() || !kv.value().is_string()) {
      throw UserError(source + ": id2label must map 0.." + std::to_string(names.size() - 1) +
                      " to label names");
    }
    names[idx] = kv.value().get<std::string>();
  }
  return names;
}

void set_labels(Json* config, const std::vector<std::string>& names) {
  Json id2label = Json::object();
  for (size_t i = 0; i < names.size(); ++i) id2label[std::to_string(i)] = names[i];
  (*config)["id2label"] = id2label;
}

void apply_dropout(Json* config, const std::optional<double>& dropout) {
  if (!dropout) return;
  (*config)["hidden_dropout_prob"] = *dropout;
  (*config)["attention_probs_dropout_prob"] = *dropout;
}

// For each of E, N, C (in that output order) the row of `names` carrying it; empty when the
// names are not one each of the three.
std::vector<int64_t> nli_rows(const std::vector<std::string>& names) {
  if (names.size() != 3) return {};
  std::vector<int64_t> rows(3, -1);
  const Coherence order[3] = {Coherence::kE, Coherence::kN, Coherence::kC};
  for (size_t i = 0; i < names.size(); ++i) {
    auto c = coherence_from_label_name(names[i]);
    if (!c) return {};
    for (int k = 0; k < 3; ++k) {
      if (order[k] != *c) continue;
      if (rows[k] != -1) return {};
      rows[k] = static_cast<int64_t>(i);
    }
  }
  return rows;
}

std::unique_ptr<model::Tokenizer> tokenizer_from(const fs::path& dir) {
  return model::load_tokenizer(dir);
}

}  // namespace

std::string architecture_for(const std::string& model_type) {
  if (model_type == "deberta-v2") return "DebertaV2ForSequenceClassification";
  if (model_type == "bert") return "BertForSequenceClassification";
  if (model_type == "roberta") return "RobertaForSequenceClassification";
  throw UserError("model_type \"" + model_type +
                  "\" is not supported (expected deberta-v2, bert or roberta)");
}

Json hf_ready_config(Json config) {
  std::string model_type = config.value("model_type", std::string());
  config["architectures"] = Json::array({architecture_for(model_type)});
  std::vector<std::string> names = id2label_names(config, "config.json");
  Json label2id = Json::object();
  for (size_t i = 0; i < names.size(); ++i) label2id[names[i]] = static_cast<int64_t>(i);
  config["label2id"] = label2id;
  if (config.contains("num_labels")) config["num_labels"] = static_cast<int64_t>(names.size());
  return config;
}

model::SequenceClassifier build_classifier(const Json& config,
                                           const model::TensorMap& weights,
                                           const std::string& source,
                                           model::LoadReport* report) {
  model::SequenceClassifier m = model::create_classifier(config, source);
  model::LoadReport r = model::load_weights(*m, weights, source, m->config().initializer_range);
  if (report) *report = r;
  return m;
}

InitializedModel initialize_model(const ModelOptions& options) {
  InitializedModel out;
  const fs::path init(options.init);
  if (fs::is_regular_file(init)) {
    // An architecture config: random weights, a fresh head.
    Json config = read_json_file(init.string());
    if (!config.is_object()) throw UserError(init.string() + ": expected a JSON object");
    set_labels(&config, kFreshHeadLabels);
    apply_dropout(&config, options.dropout);
    config = hf_ready_config(config);
    fs::path tok_dir = options.tokenizer.empty() ? init.parent_path() : fs::path(options.tokenizer);
    if (tok_dir.empty()) tok_dir = ".";
    out.tokenizer = tokenizer_from(tok_dir);
    out.model = model::create_classifier(config, init.string());
    out.note = fmt::format(
        "randomly initialised {} from the architecture config {} (fresh "
        "3-way head: {})",
        config.value("model_type", std::string("?")), init.string(),
        fmt::join(kFreshHeadLabels, ", "));
    return out;
  }

  const fs::path config_path = init / "config.json";
  Json config = read_json_file(config_path.string());
  if (!config.is_object()) throw UserError(config_path.string() + ": expected a JSON object");
  model::TensorMap weights = model::read_model_weights(init);
  out.tokenizer = tokenizer_from(options.tokenizer.empty() ? init : fs::path(options.tokenizer));

  std::vector<std::string> names = id2label_names(config, config_path.string());
  std::vector<int64_t> rows = nli_rows(names);
  std::vector<std::string> head_keys;
  for (const auto& k : kOutputLayerKeys) {
    if (weights.count(k)) head_keys.push_back(k);
  }
  bool reuse = !rows.empty() && !head_keys.empty();
  for (const auto& k : head_keys) reuse = reuse && weights.at(k).size(0) == 3;

  if (reuse) {
    // Rows by name: output i of the new head is the init's row carrying E, N, C in turn.
    torch::Tensor index = torch::tensor(rows, torch::kInt64);
    for (const auto& k : head_keys) weights[k] = weights[k].index_select(/*dim=*/0, index);
    std::vector<std::string> reordered = {names[rows[0]], names[rows[1]], names[rows[2]]};
    set_labels(&config, reordered);
    bool same_order = rows == std::vector<int64_t>{0, 1, 2};
    out.note = fmt::format(
        "reusing the NLI head of {} by name ({}){}", init.string(), fmt::join(reordered, ", "),
        same_order ? "" : fmt::format(" (reordered from {})", fmt::join(names, ", ")));
  } else {
    for (const auto& k : head_keys) weights.erase(k);
    set_labels(&config, kFreshHeadLabels);
    out.note = fmt::format("{} has no NLI head (labels: {}); training a fresh 3-way head ({})",
                           init.string(),
                           names.empty() ? "none" : fmt::format("{}", fmt::join(names, ", ")),
                           fmt::join(kFreshHeadLabels, ", "));
  }
  apply_dropout(&config, options.dropout);
  config = hf_ready_config(config);

  model::SequenceClassifier m = model::create_classifier(config, config_path.string());
  model::LoadReport report =
      model::load_weights(*m, weights, init.string(), m->config().initializer_range);
  // The output layer is expected to be missing for a fresh head; report anything else.
  model::LoadReport shown;
  for (const auto& k : report.missing) {
    bool expected = !reuse && std::find(kOutputLayerKeys.begin(), kOutputLayerKeys.end(), k) !=
                                  kOutputLayerKeys.end();
    if (!expected) shown.missing.push_back(k);
  }
  shown.unexpected = report.unexpected;
  model::log_load_report(shown, init.string());
  out.model = m;
  return out;
}

InitializedModel load_model_folder(const fs::path& dir) {
  InitializedModel out;
  const fs::path config_path = dir / "config.json";
  Json config = read_json_file(config_path.string());
  model::TensorMap weights = model::read_model_weights(dir);
  model::LoadReport report;
  out.model = build_classifier(config, weights, dir.string(), &report);
  if (!report.missing.empty()) {
    throw UserError(fmt::format("{}: the weights lack {} tensors of the model, e.g. \"{}\"",
                                dir.string(), report.missing.size(), report.missing.front()));
  }
  // Tensors Hugging Face also ignores (e.g. deberta.embeddings.position_ids) are only reported.
  model::log_load_report(report, dir.string());
  out.tokenizer = tokenizer_from(dir);
  out.note = "loaded " + dir.string();
  return out;
}

}  // namespace cohex::train
