#include "explain/model_classifier.h"

#include "core/error.h"
#include "model/classifier.h"

namespace cohex::explain {

ModelClassifier::ModelClassifier(const std::filesystem::path& dir,
                                 const model::PredictOptions& options,
                                 model::Quantize quantize)
    : options_(options) {
  model::LoadOptions load;
  load.quiet = true;
  load.quantize = quantize;
  loaded_ = model::load_pretrained(dir, load);
  try {
    coherence_ = model::coherence_labels(loaded_.model->config());
  } catch (const UserError& e) {
    throw UserError(dir.string() +
                    ": cohex explain needs a model whose labels name coherence "
                    "classes (entailment/neutral/contradiction or E/N/C): " +
                    e.what());
  }
}

PairLabel pair_label_of(const model::Prediction& p, const std::vector<Coherence>& coherence) {
  PairLabel out;
  out.label = coherence.at(static_cast<size_t>(p.label_index));
  out.model_label = p.label;
  for (size_t k = 0; k < p.probs.size() && k < coherence.size(); ++k) {
    out.probs[static_cast<size_t>(coherence[k])] += p.probs[k];
  }
  return out;
}

PairLabel ModelClassifier::classify(const std::string& premise, const std::string& hypothesis) {
  auto preds =
      model::predict(*loaded_.model, *loaded_.tokenizer, {{premise, hypothesis}}, options_);
  return pair_label_of(preds.at(0), coherence_);
}

const std::vector<std::string>& ModelClassifier::label_names() const {
  return loaded_.model->config().id2label;
}

}  // namespace cohex::explain
