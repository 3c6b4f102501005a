#include "train/evaluate.h"

#include <algorithm>
#include <numeric>
#include <stdexcept>

#include "model/autocast.h"
#include "train/distributed.h"
#include "train/optimizer.h"

namespace cohex::train {

namespace {

// Sharded validation: every rank holds its batches' losses and its rows' outputs,
// zeros elsewhere; one all-reduce sum each gives every rank all of them. Each slot is non-zero
// on one rank only, so the sums are exact (x + 0 = x). A collective rather than the store: a
// lost rank then ends the others at once, as in training's all-reduce.
void gather_scores(ProcessGroup& group,
                   std::vector<double>& batch_loss,
                   std::vector<int64_t>& output) {
  torch::Tensor losses = torch::tensor(batch_loss, torch::kFloat64);
  torch::Tensor outputs = torch::tensor(output, torch::kInt64).add_(1);  // -1 (not here) -> 0
  group.sum_in_place(losses);
  group.sum_in_place(outputs);
  outputs.sub_(1);
  for (size_t b = 0; b < batch_loss.size(); ++b) {
    batch_loss[b] = losses[static_cast<int64_t>(b)].item<double>();
  }
  for (size_t i = 0; i < output.size(); ++i) {
    output[i] = outputs[static_cast<int64_t>(i)].item<int64_t>();
    if (output[i] < 0) throw std::logic_error("sharded validation: a row was scored by no rank");
  }
}

}  // namespace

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
  const int world = options.group ? options.group->world_size() : 1;
  const int rank = options.group ? options.group->rank() : 0;
  const int64_t batches = (n + options.batch_size - 1) / options.batch_size;
  // Each batch's loss times its size, and each row's output index (-1: not scored here).
  std::vector<double> batch_loss(static_cast<size_t>(batches), 0.0);
  std::vector<int64_t> output(static_cast<size_t>(n), -1);
  for (int64_t b = rank; b < batches; b += world) {
    const int64_t start = b * options.batch_size;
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
    batch_loss[static_cast<size_t>(b)] = loss.item<double>() * static_cast<double>(idx.size());
    torch::Tensor best = logits.argmax(/*dim=*/-1);  // [batch]
    for (size_t k = 0; k < idx.size(); ++k) {
      output[static_cast<size_t>(idx[k])] = best[static_cast<int64_t>(k)].item<int64_t>();
    }
  }
  if (was_training) model.train();
  if (world > 1) gather_scores(*options.group, batch_loss, output);
  double loss_sum = 0.0;
  for (double l : batch_loss) loss_sum += l;  // batch order, as one process sums
  for (int64_t i = 0; i < n; ++i) {
    score.predicted[static_cast<size_t>(i)] =
        coherence_of_output[static_cast<size_t>(output[static_cast<size_t>(i)])];
  }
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
