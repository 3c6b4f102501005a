#pragma once
// A model that has not learnt the task answers the same for every input: one label, and
// probabilities that hardly move (a model trained for one epoch gave 0.325 / 0.326 / 0.350 on
// every pair). Its verdicts say nothing about the explanation, so `cohex explain` warns when
// the pairs it classified look like that.
//
// Degenerate, precisely: at least kDegenerateMinInputs distinct (premise, hypothesis) pairs
// were classified, every one got the same label (argmax), and every probability of every pair
// lies within kDegenerateTolerance of that class's mean over the pairs. With fewer pairs
// nothing is concluded (two pairs agree by chance too often).

#include <array>
#include <string>
#include <vector>

#include "explain/compose.h"
#include "explain/refine.h"

namespace cohex::explain {

constexpr int kDegenerateMinInputs = 3;
constexpr double kDegenerateTolerance = 0.02;

/// What the classifications of a run say about the model.
struct Degeneracy {
  bool degenerate = false;
  int inputs = 0;                   // distinct pairs considered
  Coherence label = Coherence::kN;  // their common label (meaningful when degenerate)
  std::array<double, 3> mean{};     // the mean P(C), P(E), P(N) over the pairs
  double spread = 0;                // the largest |P - mean| over pairs and classes
};

/// The rule above applied to the labels of distinct inputs.
Degeneracy label_degeneracy(const std::vector<PairLabel>& labels);

/// The rule applied to every distinct pair classified in `results` (a pair checked more than
/// once, as the plan premise is in the search, counts once).
Degeneracy model_degeneracy(const std::vector<const ExplanationResult*>& results);

/// The warning to print and to show on the pages: what was seen, what it means and what to
/// do. "" when `d` is not degenerate.
std::string degeneracy_warning(const Degeneracy& d);

}  // namespace cohex::explain
