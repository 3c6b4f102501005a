#pragma once
// What the plain generator (a config without "scale", generator.h) can make. Its
// records are drawn at random, so a count beyond what exists used to show only after a long run
// of fruitless draws. Every record needs a plan pair (plan premise, explanation) no other record
// has, and every plan pair a cell can give comes from an injection of one of the task's
// variants (distractors and background states change the scene, never the plan until the
// failure or what the explanation names) in one phrasing. enumerate_all_injections takes every
// random choice every way, so the keys below hold every plan pair the generator can make: the
// family totals they allow bound every count, and a count beyond them is refused before any
// record is drawn.

#include <cstdint>
#include <string>
#include <vector>

#include "generator/generator.h"

namespace cohex::generator {

/// The plan pairs of every (task, family, variant) cell of a plain config.
struct PlainSpace {
  std::vector<std::string> tasks;                // task names, in configuration order
  std::vector<std::vector<uint64_t>> cell_keys;  // per cell (task-major, kAllFamilies x
                                                 // {_e, _c}, as cell_weights): distinct
                                                 // plan-pair hashes (pair_key_hash)
  std::vector<long long> cell_injections;        // distinct injections per cell
  std::vector<double> weights;                   // cell_weights of the config
  std::vector<long long> column_capacity;        // per family variant: plan pairs of all tasks
  std::vector<long long> family_capacity;        // per family: of _e and _c together
  long long variants = 0;                        // task variants enumerated
  int max_count = 0;                             // the largest count whose quotas fit
};

/// Enumerates the plan pairs of `config`'s cells (no seed episodes: their plans are not the
/// library's). Cheap: one run per injection, no observation.
PlainSpace plain_space(const GeneratorConfig& config, const std::vector<TaskSpec>& library);

/// Empty when `count` records fit `space` (for each family variant, the records its cells ask
/// for are at most the distinct plan pairs of its cells; for each family, those of _e and _c
/// together at most their union); else, of what does not fit, the most oversubscribed (the
/// largest ratio of records asked to plan pairs: the family that limits the count), e.g.
/// "dropped_e and dropped_c ask for 1240 records, 672 distinct plan pairs exist".
std::string plain_shortfall(const PlainSpace& space, int count);

}  // namespace cohex::generator
