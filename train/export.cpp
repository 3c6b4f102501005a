#include "train/export.h"

#include <fmt/format.h>

#include <algorithm>
#include <stdexcept>

#include "core/error.h"
#include "core/file_kind.h"
#include "core/file_util.h"
#include "core/output_dir.h"
#include "model/auto.h"
#include "model/batching.h"
#include "model/deberta_v2.h"
#include "model/onnx_export.h"
#include "model/weights.h"
#include "train/model_card.h"
#include "train/model_init.h"

namespace cohex::train {
namespace fs = std::filesystem;

namespace {

void set_default(Json* config, const char* key, const Json& value) {
  if (!config->contains(key) || (*config)[key].is_null()) (*config)[key] = value;
}

// Writes out the DeBERTa-v2 fields config.json left to defaults, with cohex's (= transformers
// 4.27 DebertaV2Config's) values.
void fill_deberta_v2(const model::DebertaV2Config& c, Json* j) {
  set_default(j, "vocab_size", c.vocab_size);
  set_default(j, "hidden_size", c.hidden_size);
  set_default(j, "num_hidden_layers", c.num_hidden_layers);
  set_default(j, "num_attention_heads", c.num_attention_heads);
  set_default(j, "intermediate_size", c.intermediate_size);
  set_default(j, "hidden_act", c.hidden_act);
  set_default(j, "hidden_dropout_prob", c.hidden_dropout_prob);
  set_default(j, "attention_probs_dropout_prob", c.attention_probs_dropout_prob);
  set_default(j, "max_position_embeddings", c.max_position_embeddings);
  set_default(j, "type_vocab_size", c.type_vocab_size);
  set_default(j, "initializer_range", c.base.initializer_range);
  set_default(j, "layer_norm_eps", c.layer_norm_eps);
  set_default(j, "relative_attention", c.relative_attention);
  set_default(j, "max_relative_positions", c.max_relative_positions);
  if (c.pad_token_id) set_default(j, "pad_token_id", *c.pad_token_id);
  set_default(j, "position_biased_input", c.position_biased_input);
  Json pos_att = Json::array();
  if (c.p2c) pos_att.push_back("p2c");
  if (c.c2p) pos_att.push_back("c2p");
  set_default(j, "pos_att_type", pos_att);
  set_default(j, "pooler_dropout", c.pooler_dropout);
  set_default(j, "pooler_hidden_act", c.pooler_hidden_act);
  set_default(j, "pooler_hidden_size",
              c.pooler_hidden_size > 0 ? c.pooler_hidden_size : c.hidden_size);
  set_default(j, "share_att_key", c.share_att_key);
  set_default(j, "position_buckets", c.position_buckets);
  set_default(j, "norm_rel_ebd", c.norm_rel_ebd_layer_norm ? "layer_norm" : "none");
}

// Logits of a fixed probe pair, for checking the round trip.
torch::Tensor probe_logits(model::SequenceClassifierImpl& m, const model::Tokenizer& tok) {
  torch::NoGradGuard no_grad;
  m.eval();
  model::Encoding e = tok.encode_pair("Robot attempts to pick up pot. Robot sees pot on stove.",
                                      "The robot dropped the pot.", /*max_length=*/64);
  model::Batch b = model::collate({&e}, tok.pad_id(), m.uses_token_type_ids());
  return m.forward(b);
}

// The base model's attribute name in Transformers (its state-dict prefix).
std::string base_model_prefix(const std::string& model_type) {
  if (model_type == "deberta-v2") return "deberta";
  return model_type;  // "bert", "roberta"
}

}  // namespace

model::NamedTensors hf_state_dict(const model::SequenceClassifierImpl& m) {
  model::NamedTensors tensors = model::ordered_state_dict(m);
  const std::string embeddings = base_model_prefix(m.config().model_type) + ".embeddings.";
  const std::string key = embeddings + "position_ids";
  for (const auto& [name, t] : tensors) {
    if (name == key) return tensors;
  }
  const int64_t positions = m.config().raw.value("max_position_embeddings", 512);
  auto first = std::find_if(tensors.begin(), tensors.end(), [&](const auto& nt) {
    return nt.first.compare(0, embeddings.size(), embeddings) == 0;
  });
  tensors.insert(first, {key, torch::arange(positions, torch::kInt64).unsqueeze(0)});
  return tensors;
}

Json export_config(const model::SequenceClassifierImpl& m) {
  Json config = hf_ready_config(m.config().raw);
  if (const auto* d = dynamic_cast<const model::DebertaV2ClassifierImpl*>(&m)) {
    fill_deberta_v2(d->deberta_config(), &config);
  }
  config["torch_dtype"] = "float32";
  // The format written is Transformers 4.27's whatever version saved the source folder.
  config["transformers_version"] = kTransformersFormatVersion;
  return config;
}

ExportResult export_model(const fs::path& checkpoint,
                          const fs::path& out,
                          const ExportOptions& options) {
  check_exists(checkpoint.string(), "--checkpoint", "folder");
  ExportResult result;
  result.source = checkpoint;
  if (!fs::exists(checkpoint / "config.json") && fs::exists(checkpoint / "best" / "config.json")) {
    result.source = checkpoint / "best";
  }
  if (!fs::exists(result.source / "config.json")) {
    throw UserError(checkpoint.string() +
                    ": not a model folder (no config.json; expected a checkpoint-<step>/, best/, "
                    "final/ or a training output folder)");
  }
  result.out = out;
  // The folder is replaced as a whole: the output-folder rule decides whether it may be, before
  // the model is loaded.
  OutputDirRule rule;
  rule.command = "export";
  rule.force = options.force;
  rule.inputs = {checkpoint.string(), result.source.string()};
  check_output_dir(out, rule);
  InitializedModel loaded = load_model_folder(result.source);
  // Rebuilt from the export config, so that the in-memory model is exactly what is saved.
  Json config = export_config(*loaded.model);
  model::LoadReport report;
  model::SequenceClassifier exported =
      build_classifier(config, model::state_dict(*loaded.model), result.source.string(), &report);
  if (!report.missing.empty() || !report.unexpected.empty()) {
    throw std::runtime_error("export of " + result.source.string() +
                             ": the rebuilt model does not match the loaded one's tensors");
  }
  const torch::Tensor before = probe_logits(*loaded.model, *loaded.tokenizer);
  // Checked before it is renamed into place, so a failed check leaves `out` as it was.
  write_output_dir(out, rule, [&](const fs::path& tmp) {
    // save_pretrained's folder (config.json, tokenizer files) with the weights as asked.
    model::write_config_and_tokenizer(*exported, *loaded.tokenizer, tmp);
    model::write_weights(tmp, hf_state_dict(*exported), options.format, options.max_shard_bytes);
    if (options.format == model::WeightsFormat::kOnnx ||
        options.format == model::WeightsFormat::kOnnxFp16) {
      model::OnnxExportOptions onnx;
      onnx.fp16_weights = options.format == model::WeightsFormat::kOnnxFp16;
      onnx.external_data = options.onnx_external_data;
      model::write_onnx(*exported, tmp / "model.onnx", onnx);
    }
    write_file_atomic(tmp / "README.md",
                      model_card(config, result.source, training_run_of(result.source)));
    // Each kind of weight file written, read back into a fresh model.
    std::vector<fs::path> files;
    for (const char* name : {"model.safetensors", "model.safetensors.index.json",
                             "pytorch_model.bin", "pytorch_model.bin.index.json"}) {
      if (fs::exists(tmp / name)) files.push_back(tmp / name);
    }
    for (const fs::path& file : files) {
      const std::string name = file.filename().string();
      const model::TensorMap weights = name == "model.safetensors" ? model::read_safetensors(file)
                                       : name == "pytorch_model.bin"
                                           ? model::read_pytorch_bin(file)
                                           : model::read_sharded_weights(file);
      model::SequenceClassifier reloaded =
          build_classifier(config, weights, file.string(), /*report=*/nullptr);
      if (!torch::equal(before, probe_logits(*reloaded, *loaded.tokenizer))) {
        throw std::runtime_error("export of " + result.source.string() + " to " + out.string() +
                                 ": " + name + " changed the model's logits");
      }
    }
  });
  return result;
}

}  // namespace cohex::train
