#pragma once
// Classification metrics of the paper's tables (per-class F1 for ⊥/⊨/⊭ and macro-F1), with
// scikit-learn's semantics so that numbers are comparable with the authors' Python evaluation.

#include <array>
#include <vector>

#include "core/labels.h"

namespace cohex::eval {

/// Precision, recall, F1 and support of one class.
struct ClassMetrics {
  double precision = 0.0;  // TP / (TP + FP); 0 when the class was never predicted
  double recall = 0.0;     // TP / (TP + FN); 0 when the class never occurs in gold
  double f1 = 0.0;         // 2PR / (P + R); 0 when P + R = 0
  long long support = 0;   // number of gold examples of the class
};

/// A 3×3 confusion matrix indexed [gold][predicted] in the order C, E, N (Coherence's order).
using ConfusionMatrix = std::array<std::array<long long, kNumCoherence>, kNumCoherence>;

/// Every number one row of report.json holds for a set of examples.
struct Metrics {
  long long n = 0;           // number of examples
  double accuracy = 0.0;     // fraction predicted correctly; 0 for an empty set
  double macro_f1 = 0.0;     // unweighted mean of the three per-class F1s
  double weighted_f1 = 0.0;  // per-class F1s weighted by support; 0 for an empty set
  std::array<ClassMetrics, kNumCoherence> per_class{};  // indexed by Coherence (C, E, N)
  ConfusionMatrix confusion{};                          // [gold][predicted]

  /// The metrics of class `c`.
  const ClassMetrics& of(Coherence c) const { return per_class[static_cast<int>(c)]; }
};

/// Computes the metrics of `predicted` against `gold` (same length, paired by index).
///
/// Semantics are scikit-learn's `precision_recall_fscore_support`, `accuracy_score` and
/// `confusion_matrix` called with `labels=["C", "E", "N"]` and `zero_division=0`: all three
/// classes are always reported and averaged, even one absent from both lists (its precision,
/// recall and F1 are then 0 and it still counts in the macro average). Throws
/// std::invalid_argument when the lengths differ (a caller bug, not user input).
Metrics compute_metrics(const std::vector<Coherence>& gold,
                        const std::vector<Coherence>& predicted);

}  // namespace cohex::eval
