#include "train/evaluate.h"

#include <algorithm>
#include <numeric>

#include "model/autocast.h"
#include "train/optimizer.h"

namespace cohex::train {

SplitScore evaluate_split(model::SequenceClassifierImpl& model,
                          const EncodedSplit& split,
                          const std::vector<Coherence>& coherence_of_output,
                          const ScoreOptions& options) {
  const bool was_training = model.is_training();
  model.eval();
  torch::NoGradGuard no_grad;
  const int64_t n = static_cast<int64_t>(split.size());
  // Rows sorted by length (stable), so that a batch pads little; results go back by index.
  std::vector<int64_t> order(static_cast<size_t>(n));
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int64_t a, int64_t b) {
    return split.encodings[static_cast<size_t>(a)].input_ids.size() <
           split.encodings[static_cast<size_t>(b)].input_ids.size();
  });
  SplitScore score;
  score.predicted.assign(static_cast<size_t>(n), Coherence::kN);
  double loss_sum = 0.0;
  for (int64_t start = 0; start < n; start += options.batch_size) {
    const int64_t end = std::min<int64_t>(n, start + options.batch_size);
    std::vector<int64_t> idx(order.begin() + start, order.begin() + end);
    LabelledBatch batch = make_batch(split, idx, options.pad_id, options.with_token_types);
    torch::Tensor logits;  // [batch, labels] float32
    {
      model::Bf16Autocast autocast(options.bf16);
      logits = model.forward(batch.inputs).to(torch::kFloat32);
    }
    torch::Tensor loss =
        label_smoothed_cross_entropy(logits, batch.targets, options.label_smoothing);
    loss_sum += loss.item<double>() * static_cast<double>(idx.size());
    torch::Tensor best = logits.argmax(/*dim=*/-1);  // [batch]
    for (size_t k = 0; k < idx.size(); ++k) {
      score.predicted[static_cast<size_t>(idx[k])] =
          coherence_of_output[static_cast<size_t>(best[static_cast<int64_t>(k)].item<int64_t>())];
    }
  }
  if (was_training) model.train();
  score.loss = n > 0 ? loss_sum / static_cast<double>(n) : 0.0;
  score.metrics = eval::compute_metrics(split.gold, score.predicted);
  return score;
}

OrderedJson metrics_json(const eval::Metrics& m) {
  OrderedJson j;
  j["n"] = m.n;
  j["accuracy"] = m.accuracy;
  j["macro_f1"] = m.macro_f1;
  j["weighted_f1"] = m.weighted_f1;
  OrderedJson per_class;
  for (Coherence c : {Coherence::kC, Coherence::kE, Coherence::kN}) {
    const eval::ClassMetrics& cm = m.of(c);
    per_class[to_string(c)] = {
        {"precision", cm.precision}, {"recall", cm.recall}, {"f1", cm.f1}, {"support", cm.support}};
  }
  j["per_class"] = per_class;
  return j;
}

}  // namespace cohex::train
