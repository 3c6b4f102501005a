// Observations that show nothing of a missing_c claim (unobserved_claims.h).

#include "generator/unobserved_claims.h"

#include "generator/generator.h"

namespace cohex::generator {

std::vector<ObservationItem> unobserved_claim_items(const Injection& injection,
                                                    const std::vector<ObservationItem>& items) {
  const int i = injection.explained_step;
  auto verdict = [&](const std::vector<ObservationItem>& some) {
    return label_record(injection.episode, i, some, {injection.claim}).second.label;
  };
  std::vector<ObservationItem> out;
  for (const ObservationItem& item : items) {
    if (verdict({item}) == Coherence::kN) out.push_back(item);
  }
  // Facts that say nothing alone can still say something together (a support chain).
  if (!out.empty() && verdict(out) != Coherence::kN) out.clear();
  return out;
}

void hide_claim_evidence(const Injection& injection,
                         double share,
                         Rng* rng,
                         std::vector<ObservationItem>* items) {
  if (injection.family != Family::kMissing || !injection.contradicting || share <= 0) return;
  if (!rng->chance(share)) return;
  std::vector<ObservationItem> unobserved = unobserved_claim_items(injection, *items);
  if (!unobserved.empty()) *items = std::move(unobserved);
}

}  // namespace cohex::generator
