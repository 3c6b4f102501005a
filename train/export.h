#pragma once
// `cohex export`: a trained model as a Hugging Face folder that Transformers'
// AutoModelForSequenceClassification.from_pretrained loads.

#include <filesystem>

#include "core/json_fields.h"
#include "model/classifier.h"
#include "model/weights_export.h"

namespace cohex::train {

/// What export_model did.
struct ExportResult {
  std::filesystem::path source;  // the model folder read (DIR, or DIR/best for a run folder)
  std::filesystem::path out;     // the folder written
};

/// The config.json an export carries: `config` with `architectures`, label2id consistent with
/// id2label (hf_ready_config), `torch_dtype` "float32", `transformers_version` the format's
/// (kTransformersFormatVersion, train/model_card.h), and, for DeBERTa-v2, every field the
/// architecture reads that `config` leaves to a default written out with the value cohex used
/// (so that the folder does not depend on Transformers' defaults).
Json export_config(const model::SequenceClassifierImpl& model);

/// How an export writes its weights.
struct ExportOptions {
  model::WeightsFormat format = model::WeightsFormat::kBoth;  // which weight files to write
  uint64_t max_shard_bytes = 0;     // shard above this many bytes (0 = one file per format)
  bool force = false;               // take an output folder that is not a previous export
  bool onnx_external_data = false;  // with an ONNX format: weights in model.onnx_data beside it
};

/// The state dict Transformers' save_pretrained writes for `model`: its tensors in
/// Module.state_dict() order, plus the embeddings' `position_ids` buffer (an int64 arange
/// [1, max_position_embeddings] that cohex derives rather than stores) where Transformers 4.27
/// keeps it, first among the embeddings' tensors.
model::NamedTensors hf_state_dict(const model::SequenceClassifierImpl& model);

/// Reads the model folder `checkpoint` (a checkpoint-<step>/, best/, final/, any Hugging Face
/// folder cohex can load; or a training output_dir, whose best/ is taken) and writes `out`
/// atomically: config.json (export_config), the weights as `options` asks (hf_state_dict;
/// model.safetensors and/or pytorch_model.bin, sharded above options.max_shard_bytes), the
/// tokenizer files and README.md, the model card (train/model_card.h) with what the training
/// run beside `checkpoint` recorded. Every weight file written is read back and checked to give
/// bit-identical logits on a probe pair; a mismatch throws std::runtime_error (a bug, never
/// expected). Optimiser state is not copied. `out` follows the output-folder rule
/// (core/output_dir.h): created, or replaced when it is a previous export, or anything but the
/// working directory and the inputs with `force`.
ExportResult export_model(const std::filesystem::path& checkpoint,
                          const std::filesystem::path& out,
                          const ExportOptions& options = {});

}  // namespace cohex::train
