#include "eval/model_predictions.h"

#include "core/error.h"
#include "model/auto.h"
#include "model/predict.h"

namespace cohex::eval {

std::vector<PredictionRow> predict_rows(const std::filesystem::path& model_dir,
                                        const std::vector<PairRecord>& data,
                                        const ModelRunOptions& options) {
  model::LoadOptions load;
  load.quantize = options.quantize;
  model::LoadedModel loaded = model::load_pretrained(model_dir, load);
  // Map the head's labels before the (long) run, so that an unmappable model fails at once with
  // the label it cannot map (issue on models: entailment→E, neutral→N, contradiction→C).
  const std::vector<Coherence> coherence_of_output =
      model::coherence_labels(loaded.model->config());

  std::vector<std::pair<std::string, std::string>> pairs;
  pairs.reserve(data.size());
  for (const PairRecord& p : data) pairs.emplace_back(p.premise, p.hypothesis);
  model::PredictOptions predict_options;
  predict_options.batch_size = options.batch_size;
  predict_options.max_length = options.max_length;
  std::vector<model::Prediction> predictions =
      model::predict(*loaded.model, *loaded.tokenizer, pairs, predict_options);

  std::vector<PredictionRow> rows;
  rows.reserve(predictions.size());
  for (size_t i = 0; i < predictions.size(); ++i) {
    const model::Prediction& p = predictions[i];
    if (!p.coherence || p.probs.size() != coherence_of_output.size()) {
      throw UserError(model_dir.string() + ": row " + std::to_string(i + 1) +
                      ": the model's output does not map to E/N/C labels");
    }
    // Probabilities regrouped into C, E, N order; several outputs with one coherence name
    // (not the case for MNLI heads) add up.
    std::array<double, kNumCoherence> probs{};
    for (size_t k = 0; k < p.probs.size(); ++k) {
      probs[static_cast<int>(coherence_of_output[k])] += p.probs[k];
    }
    rows.push_back({*p.coherence, probs, std::nullopt});
  }
  return rows;
}

}  // namespace cohex::eval
