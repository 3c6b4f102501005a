#include "explain/compose.h"

#include <stdexcept>

namespace cohex::explain {

const char* to_string(LabelSource source) {
  return source == LabelSource::kRules ? "rules" : "model";
}

PremiseKind premise_kind_of(const std::string& name) {
  if (name.rfind("E^pi_", 0) == 0) return PremiseKind::kPlan;
  if (name.rfind("E^O_", 0) == 0) return PremiseKind::kObservation;
  return PremiseKind::kOther;
}

std::vector<Comparison> all_ordered_comparisons(int l) {
  std::vector<Comparison> out;
  for (int h = 0; h < l; ++h) {
    for (int p = 0; p < l; ++p) {
      if (p != h) out.push_back({p, h});
    }
  }
  return out;
}

Composition compose_comparisons(PairClassifier& classifier,
                                const std::vector<Explanation>& explanations,
                                const std::vector<Comparison>& comparisons) {
  const int l = static_cast<int>(explanations.size());
  for (const auto& c : comparisons) {
    if (c.premise < 0 || c.premise >= l || c.hypothesis < 0 || c.hypothesis >= l ||
        c.premise == c.hypothesis) {
      throw std::invalid_argument("compose_comparisons: bad comparison (" +
                                  std::to_string(c.premise) + ", " + std::to_string(c.hypothesis) +
                                  ") of " + std::to_string(l));
    }
  }
  Composition out;
  out.planned = static_cast<int>(comparisons.size());
  std::vector<Coherence> labels;
  for (size_t k = 0; k < comparisons.size(); ++k) {
    const Explanation& p = explanations[static_cast<size_t>(comparisons[k].premise)];
    const Explanation& h = explanations[static_cast<size_t>(comparisons[k].hypothesis)];
    Classified c{p.name, h.name, p.text, h.text,
                 classifier.classify_premise(p.text, h.text, premise_kind_of(p.name))};
    labels.push_back(c.result.label);
    out.classified.push_back(std::move(c));
    // Sec. III-B: one contradiction makes the whole explanation incoherent, so the remaining
    // comparisons cannot change the verdict.
    if (labels.back() == Coherence::kC) {
      out.stopped_early = k + 1 < comparisons.size();
      break;
    }
  }
  out.verdict = compose(labels);
  return out;
}

Composition compose_all(PairClassifier& classifier, const std::vector<Explanation>& explanations) {
  return compose_comparisons(classifier, explanations,
                             all_ordered_comparisons(static_cast<int>(explanations.size())));
}

Composition compose_graphic_text(PairClassifier& classifier,
                                 const Explanation& plan,
                                 const Explanation& observation,
                                 const Explanation& text) {
  return compose_comparisons(classifier, {plan, observation, text}, {{0, 2}, {1, 2}});
}

}  // namespace cohex::explain
