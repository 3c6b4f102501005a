#pragma once
// Scoring a model on a split during training (validation, best-model selection, test).

#include <vector>

#include "core/json_fields.h"
#include "core/labels.h"
#include "eval/metrics.h"
#include "model/classifier.h"
#include "train/data.h"

namespace cohex::train {

class ProcessGroup;

/// How evaluate_split batches and scores.
struct ScoreOptions {
  int batch_size = 8;             // pairs per forward pass
  long long pad_id = 0;           // the tokenizer's padding id
  bool with_token_types = true;   // whether batches carry token_type_ids
  double label_smoothing = 0.0;   // ε of the reported loss (as Hugging Face's evaluation loss)
  bool bf16 = false;              // forwards under bf16 autocast (model/autocast.h)
  ProcessGroup* group = nullptr;  // data-parallel: each rank scores every world-th batch, then
                                  // all ranks gather the predictions (every rank must call)
};

/// Predictions and scores of a model on a split.
struct SplitScore {
  eval::Metrics metrics;             // scikit-learn semantics, classes C, E, N
  double loss = 0.0;                 // mean label-smoothed cross entropy over the rows
  std::vector<Coherence> predicted;  // argmax label per row, in row order
};

/// Runs `model` over `split` in eval mode without autograd (batches of rows sorted by length,
/// each padded to its longest; results in row order), then puts the model back in train mode
/// if it was. `coherence_of_output[i]` is the label of output i. With `options.group`, rank r
/// runs batches r, r + world, ... and every rank returns the whole split's score, the same as
/// one process would compute from the same batch results (the loss summed in batch order).
SplitScore evaluate_split(model::SequenceClassifierImpl& model,
                          const EncodedSplit& split,
                          const std::vector<Coherence>& coherence_of_output,
                          const ScoreOptions& options);

/// {"n", "accuracy", "macro_f1", "weighted_f1", "per_class": {"C"|"E"|"N": {"precision",
/// "recall", "f1", "support"}}} (the layout of eval's report.json).
OrderedJson metrics_json(const eval::Metrics& metrics);

}  // namespace cohex::train
