#include "explain/degenerate.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <set>
#include <utility>

namespace cohex::explain {

Degeneracy label_degeneracy(const std::vector<PairLabel>& labels) {
  Degeneracy d;
  d.inputs = static_cast<int>(labels.size());
  if (labels.empty()) return d;
  bool same = true;
  for (const auto& l : labels) {
    same = same && l.label == labels.front().label;
    for (size_t c = 0; c < 3; ++c) d.mean[c] += l.probs[c] / static_cast<double>(labels.size());
  }
  for (const auto& l : labels) {
    for (size_t c = 0; c < 3; ++c) d.spread = std::max(d.spread, std::abs(l.probs[c] - d.mean[c]));
  }
  d.label = labels.front().label;
  d.degenerate = same && d.inputs >= kDegenerateMinInputs && d.spread <= kDegenerateTolerance;
  return d;
}

Degeneracy model_degeneracy(const std::vector<const ExplanationResult*>& results) {
  std::set<std::pair<std::string, std::string>> seen;
  std::vector<PairLabel> labels;
  for (const ExplanationResult* r : results) {
    for (const auto& check : r->checks) {
      for (const auto& c : check.composition.classified) {
        // A rule label (--rules-first) is the rule checker's, not the model's.
        if (c.result.source == LabelSource::kRules) continue;
        if (seen.insert({c.premise, c.hypothesis}).second) labels.push_back(c.result);
      }
    }
  }
  return label_degeneracy(labels);
}

std::string degeneracy_warning(const Degeneracy& d) {
  if (!d.degenerate) return "";
  char probs[96];
  std::snprintf(probs, sizeof probs, "P(⊥) %.3f, P(⊨) %.3f, P(⊭) %.3f", d.mean[0], d.mean[1],
                d.mean[2]);
  char tol[16];
  std::snprintf(tol, sizeof tol, "%g", kDegenerateTolerance);
  return std::string("the model is degenerate: it answered ") + coherence_symbol(d.label) + " (" +
         to_string(d.label) + ") with " + probs + " (each within " + tol + " of its mean) on all " +
         std::to_string(d.inputs) +
         " distinct pairs classified. The model answers the same for every input: it has not "
         "learnt the task, and its verdicts here say nothing about the explanation; train "
         "longer or check its data (the labels of its training pairs, the task's split)";
}

}  // namespace cohex::explain
