#include "model/auto.h"

#include "core/error.h"
#include "core/file_util.h"
#include "model/bert.h"
#include "model/deberta_v2.h"
#include "model/roberta.h"

namespace cohex::model {
namespace fs = std::filesystem;

namespace {

// The architectures cohex implements, one row per config.json model_type: the Hugging Face
// class a saved folder names in "architectures", how to build one, and the longest input its
// config allows.
struct Architecture {
  const char* model_type;
  const char* hf_class;
  SequenceClassifier (*make)(const Json& config, const std::string& source);
  int64_t (*max_length)(const Json& config, const std::string& source);
};

const Architecture kArchitectures[] = {
    {"deberta-v2", "DebertaV2ForSequenceClassification", make_deberta_v2,
     [](const Json& config, const std::string& source) {
       return max_input_length(parse_deberta_v2_config(config, source));
     }},
    {"bert", "BertForSequenceClassification", make_bert,
     [](const Json& config, const std::string& source) {
       return max_input_length(parse_bert_config(config, source));
     }},
    {"roberta", "RobertaForSequenceClassification", make_roberta,
     [](const Json& config, const std::string& source) {
       return max_input_length(parse_bert_config(config, source, true));
     }},
};

// The row of `model_type`; nullptr when cohex has none.
const Architecture* find_architecture(const std::string& model_type) {
  for (const Architecture& a : kArchitectures) {
    if (model_type == a.model_type) return &a;
  }
  return nullptr;
}

std::string architecture_of(const std::string& model_type) {
  const Architecture* a = find_architecture(model_type);
  if (a == nullptr) throw UserError("model_type \"" + model_type + "\" cannot be saved");
  return a->hf_class;
}

// The model_type of a config.json object; UserError naming `source` when missing.
std::string model_type_of(const Json& config, const std::string& source) {
  if (!config.is_object()) throw UserError(source + ": expected a JSON object");
  auto it = config.find("model_type");
  if (it == config.end() || !it->is_string()) {
    throw UserError(source + ": missing or non-string \"model_type\"");
  }
  return it->get<std::string>();
}

// The row of the config's model_type; UserError naming `source` when cohex has none.
const Architecture& architecture_for(const Json& config, const std::string& source) {
  const std::string type = model_type_of(config, source);
  const Architecture* a = find_architecture(type);
  if (a == nullptr) {
    throw UserError(source + ": model_type \"" + type +
                    "\" is not supported (expected deberta-v2, bert or roberta)");
  }
  return *a;
}

}  // namespace

SequenceClassifier create_classifier(const Json& config, const std::string& source) {
  return architecture_for(config, source).make(config, source);
}

int64_t max_input_length_of(const Json& config, const std::string& source) {
  return architecture_for(config, source).max_length(config, source);
}

LoadedModel load_pretrained(const fs::path& dir, const LoadOptions& options) {
  if (!fs::is_directory(dir)) throw UserError(dir.string() + ": model folder not found");
  const fs::path config_path = dir / "config.json";
  if (!fs::exists(config_path)) throw UserError(config_path.string() + ": file not found");
  Json config = read_json_file(config_path.string());
  if (options.dropout) {
    if (*options.dropout < 0 || *options.dropout >= 1) {
      throw UserError("dropout must be in [0, 1), got " + std::to_string(*options.dropout));
    }
    config["hidden_dropout_prob"] = *options.dropout;
    config["attention_probs_dropout_prob"] = *options.dropout;
  }
  LoadedModel loaded;
  loaded.model = create_classifier(config, config_path.string());
  // The file read_model_weights picks, so that errors and warnings name it.
  const fs::path weights_path = weights_file(dir);
  TensorMap weights = read_model_weights(dir);
  loaded.report = load_weights(*loaded.model, weights, weights_path.string(),
                               loaded.model->config().initializer_range);
  if (!options.quiet) log_load_report(loaded.report, weights_path.string());
  loaded.tokenizer = load_tokenizer(dir);
  loaded.model->eval();
  quantize_model(*loaded.model, options.quantize);
  return loaded;
}

void write_config_and_tokenizer(SequenceClassifierImpl& model,
                                const Tokenizer& tokenizer,
                                const fs::path& dir) {
  const ClassifierConfig& c = model.config();
  OrderedJson config = OrderedJson::parse(c.raw.dump());
  OrderedJson id2label = OrderedJson::object(), label2id = OrderedJson::object();
  for (size_t i = 0; i < c.id2label.size(); ++i) {
    id2label[std::to_string(i)] = c.id2label[i];
    label2id[c.id2label[i]] = static_cast<long long>(i);
  }
  config["architectures"] = OrderedJson::array({architecture_of(c.model_type)});
  config["model_type"] = c.model_type;
  config["id2label"] = id2label;
  config["label2id"] = label2id;
  config.erase("num_labels");  // id2label defines the labels
  write_file_atomic(dir / "config.json", config.dump(2) + "\n");
  tokenizer.save(dir);
}

void save_pretrained(SequenceClassifierImpl& model,
                     const Tokenizer& tokenizer,
                     const fs::path& dir) {
  TensorMap tensors = state_dict(model);
  write_dir_atomic(dir, [&](const fs::path& tmp) {
    write_config_and_tokenizer(model, tokenizer, tmp);
    write_safetensors(tmp / "model.safetensors", tensors, {{"format", "pt"}});
  });
}

}  // namespace cohex::model
