#pragma once
// A trained sequence-pair classifier (a Hugging Face folder, model/auto.h) behind the
// PairClassifier interface of the composition.

#include <filesystem>
#include <memory>

#include "explain/compose.h"
#include "model/auto.h"
#include "model/predict.h"

namespace cohex::explain {

/// The composition's label of a model prediction: the label mapped by `coherence` (per output
/// index), the probabilities summed per coherence class, the model's own label name.
PairLabel pair_label_of(const model::Prediction& prediction,
                        const std::vector<Coherence>& coherence);

/// Classifies pairs with a model folder; its labels must map to coherence by name
/// (entailment/neutral/contradiction or E/N/C).
class ModelClassifier : public PairClassifier {
 public:
  /// Loads `dir` (its Linear layers int8 with Quantize::kInt8, model/quantize.h); UserError
  /// naming the folder when it cannot be loaded or when its labels do not name coherence
  /// classes (e.g. LABEL_0, LABEL_1, ...).
  ModelClassifier(const std::filesystem::path& dir,
                  const model::PredictOptions& options,
                  model::Quantize quantize = model::Quantize::kNone);

  /// One forward pass for one pair.
  PairLabel classify(const std::string& premise, const std::string& hypothesis) override;

  /// The model's label names in output order.
  const std::vector<std::string>& label_names() const;

 private:
  model::LoadedModel loaded_;
  model::PredictOptions options_;
  std::vector<Coherence> coherence_;  // per output index
};

}  // namespace cohex::explain
