#pragma once
// `cohex export`: a trained model as a Hugging Face folder that Transformers'
// AutoModelForSequenceClassification.from_pretrained loads.

#include <filesystem>

#include "core/json_fields.h"
#include "model/classifier.h"

namespace cohex::train {

/// What export_model did.
struct ExportResult {
  std::filesystem::path source;  // the model folder read (DIR, or DIR/best for a run folder)
  std::filesystem::path out;     // the folder written
};

/// The config.json an export carries: `config` with `architectures`, label2id consistent with
/// id2label (hf_ready_config), `torch_dtype` "float32", and, for DeBERTa-v2, every field the
/// architecture reads that `config` leaves to a default written out with the value cohex used
/// (so that the folder does not depend on Transformers' defaults).
Json export_config(const model::SequenceClassifierImpl& model);

/// Reads the model folder `checkpoint` (a checkpoint-<step>/, best/, final/, any Hugging Face
/// folder cohex can load; or a training output_dir, whose best/ is taken) and writes `out`
/// atomically: config.json (export_config), model.safetensors and the tokenizer files. The
/// written folder is reloaded and checked to give bit-identical logits on a probe pair; a
/// mismatch throws std::runtime_error (a bug, never expected). Optimiser state is not copied.
/// `out` follows the output-folder rule (core/output_dir.h): created, or replaced when it is a
/// previous export, or anything but the working directory and the inputs with `force`.
ExportResult export_model(const std::filesystem::path& checkpoint,
                          const std::filesystem::path& out,
                          bool force = false);

}  // namespace cohex::train
