#pragma once
// Observations that show nothing of a missing_c claim (generator fidelity). In the
// authors' training pairs (preprocessed/train.csv) 21 of the 32 missing_c observation pairs are
// N, not C: their observation names only the scene around the attempted step ("fridge (open),
// countertop is on the left of coffee machine"), never the gripper or the claimed step's
// effect, so neither it nor its negation is observed. cohex's observe() always shows that
// evidence, so every generated missing_c observation pair was C. The config key
// "missing_c_unobserved_share" gives that share of missing_c records such an observation.

#include <vector>

#include "generator/episode.h"
#include "generator/failures.h"
#include "generator/rng.h"

namespace cohex::generator {

/// The items of `items` that, each on its own, leave `injection`'s claim unobserved (N) at its
/// explained step; empty when none does, or when together they do not.
std::vector<ObservationItem> unobserved_claim_items(const Injection& injection,
                                                    const std::vector<ObservationItem>& items);

/// For a missing_c injection and a positive `share`: with probability `share` (one draw of
/// `rng`; none otherwise, so that configs without the key generate what they did), replaces
/// `items` by unobserved_claim_items when that is not empty.
void hide_claim_evidence(const Injection& injection,
                         double share,
                         Rng* rng,
                         std::vector<ObservationItem>* items);

}  // namespace cohex::generator
