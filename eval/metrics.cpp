#include "eval/metrics.h"

#include <stdexcept>
#include <string>

namespace cohex::eval {

namespace {

// scikit-learn's _prf_divide with zero_division=0: a 0/0 ratio is 0, not NaN.
double divide_or_zero(double numerator, double denominator) {
  return denominator == 0.0 ? 0.0 : numerator / denominator;
}

}  // namespace

Metrics compute_metrics(const std::vector<Coherence>& gold,
                        const std::vector<Coherence>& predicted) {
  if (gold.size() != predicted.size()) {
    throw std::invalid_argument("compute_metrics: " + std::to_string(gold.size()) +
                                " gold labels but " + std::to_string(predicted.size()) +
                                " predictions");
  }
  Metrics m;
  m.n = static_cast<long long>(gold.size());
  for (size_t i = 0; i < gold.size(); ++i) {
    ++m.confusion[static_cast<int>(gold[i])][static_cast<int>(predicted[i])];
  }

  long long correct = 0;
  double f1_sum = 0.0;
  double weighted_sum = 0.0;
  for (int c = 0; c < kNumCoherence; ++c) {
    long long tp = m.confusion[c][c];
    long long predicted_c = 0;  // column sum: TP + FP
    long long gold_c = 0;       // row sum: TP + FN
    for (int k = 0; k < kNumCoherence; ++k) {
      predicted_c += m.confusion[k][c];
      gold_c += m.confusion[c][k];
    }
    ClassMetrics& cm = m.per_class[c];
    cm.support = gold_c;
    cm.precision = divide_or_zero(static_cast<double>(tp), static_cast<double>(predicted_c));
    cm.recall = divide_or_zero(static_cast<double>(tp), static_cast<double>(gold_c));
    // F-beta with beta = 1 from precision and recall, as scikit-learn 1.2 computes it
    // (sklearn/metrics/_classification.py, precision_recall_fscore_support).
    cm.f1 = divide_or_zero(2.0 * cm.precision * cm.recall, cm.precision + cm.recall);
    correct += tp;
    f1_sum += cm.f1;
    weighted_sum += cm.f1 * static_cast<double>(gold_c);
  }
  m.accuracy = divide_or_zero(static_cast<double>(correct), static_cast<double>(m.n));
  m.macro_f1 = f1_sum / kNumCoherence;
  m.weighted_f1 = divide_or_zero(weighted_sum, static_cast<double>(m.n));
  return m;
}

}  // namespace cohex::eval
