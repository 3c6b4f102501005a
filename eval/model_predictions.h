#pragma once
// Running a classifier over split-TSV rows to get coherence predictions (`cohex eval --model`).

#include <filesystem>
#include <vector>

#include "core/pair_record.h"
#include "eval/predictions_file.h"
#include "model/quantize.h"

namespace cohex::eval {

/// How predict_rows runs the model.
struct ModelRunOptions {
  int batch_size = 32;   // pairs per forward pass
  int max_length = 512;  // truncation length in tokens, special tokens included
  model::Quantize quantize = model::Quantize::kNone;  // kInt8: int8 Linear layers (quantize.h)
};

/// Loads the Hugging Face folder `model_dir` (with options.quantize) and predicts every
/// (premise, hypothesis) row.
///
/// The model's own head is used and its labels are mapped to E/N/C by name (entailment→E,
/// neutral→N, contradiction→C), so zero-shot MNLI checkpoints (the paper's Table I baselines)
/// and fine-tuned coherence models work alike. A model whose labels do not map is a UserError.
std::vector<PredictionRow> predict_rows(const std::filesystem::path& model_dir,
                                        const std::vector<PairRecord>& data,
                                        const ModelRunOptions& options);

}  // namespace cohex::eval
