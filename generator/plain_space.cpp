// The plan pairs a plain config can make and the counts they allow (plain_space.h).

#include "generator/plain_space.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <unordered_set>

#include "data/pairs.h"

namespace cohex::generator {

using data::pair_key_hash;
using data::plan_premise;
using rules::kOpenable;
namespace {

// The plan premise exactly as generate() forms a record's (before its task id is set); its plan
// pair key is this, a tab and the explanation.
std::string plain_plan_premise(const Injection& inj, PlanStyle style) {
  Triplet t;
  t.plan_until_failure = plan_until_failure_text(inj, style);
  return plan_premise(t);
}

// Counts of the union of some cells' key sets.
long long union_size(const std::vector<const std::vector<uint64_t>*>& sets) {
  std::unordered_set<uint64_t> all;
  for (const auto* s : sets) all.insert(s->begin(), s->end());
  return static_cast<long long>(all.size());
}

// Every injection of a variant in every scene the generator can draw for it. Distractors only
// add types the scene lacks, which an edit creates anyway; background states open appliances,
// and an opened one's contents become blockers and occupants (they are no longer enclosed), so
// the scene with every such appliance open has every candidate the others have.
std::vector<Injection> variant_injections(const TaskVariant& v,
                                          const GeneratorConfig& config,
                                          Family f,
                                          bool c) {
  std::vector<Injection> out =
      enumerate_all_injections(v.scene, v.plan, v.goal, f, c, config.injection);
  if (config.background_state_share <= 0) return out;
  Scene open = v.scene;
  bool opened = false;
  for (const std::string& id : background_appliances(open, v.plan)) {
    Object* o = open.find(id);
    if (o->type->has(kOpenable) && !o->state.open) o->state.open = opened = true;
  }
  if (!opened) return out;
  for (Injection& inj : enumerate_all_injections(open, v.plan, v.goal, f, c, config.injection)) {
    out.push_back(std::move(inj));
  }
  return out;
}

std::string cell_name(size_t column) {
  return family_variant_name(kAllFamilies[column / 2], column % 2 == 1);
}

}  // namespace

PlainSpace plain_space(const GeneratorConfig& config, const std::vector<TaskSpec>& library) {
  PlainSpace space;
  const std::vector<const TaskSpec*> tasks = selected_tasks(config, library);
  space.weights = cell_weights(config, library, tasks);
  for (const TaskSpec* task : tasks) {
    space.tasks.push_back(task->name);
    space.variants += static_cast<long long>(task->variants.size());
    for (Family f : kAllFamilies) {
      for (bool c : {false, true}) {
        std::unordered_set<uint64_t> keys, injections;
        for (const TaskVariant& v : task->variants) {
          for (const Injection& inj : variant_injections(v, config, f, c)) {
            // A plan verdict of C makes every record of it C, whatever it observes: an _e cell
            // never keeps it (generate's rule-label check). Other verdicts depend on the
            // observation drawn; the injection counts.
            const Verdict plan_v =
                label_record(inj.episode, inj.explained_step, {}, {inj.claim}).first;
            if (!c && plan_v.label == Coherence::kC) continue;
            const std::string premise = plain_plan_premise(inj, config.plan_style) + "\t";
            uint64_t every = 0;  // the injection's identity: all its plan pairs
            auto add = [&](const std::string& explanation) {
              const uint64_t key = pair_key_hash(premise + explanation);
              keys.insert(key);
              every = every * 0x100000001b3ULL + key;
            };
            // generate() takes an authors' template with probability authors_phrasing_share
            // and cohex's phrasing otherwise or where the drawn template does not fit the
            // injection; at a share of 1 only the latter.
            bool cohex_phrasings = config.authors_phrasing_share < 1;
            if (config.authors_phrasing_share > 0) {
              for (int k = 0; k < authors_phrasing_count(f); ++k) {
                if (auto theirs = explain_authors(inj, task->name, k)) {
                  add(*theirs);
                } else {
                  cohex_phrasings = true;
                }
              }
            }
            if (cohex_phrasings) {
              for (int p = 0; p < phrasing_count(f); ++p) add(explain(inj, task->name, p));
            }
            injections.insert(every);
          }
        }
        space.cell_keys.emplace_back(keys.begin(), keys.end());
        std::sort(space.cell_keys.back().begin(), space.cell_keys.back().end());
        space.cell_injections.push_back(static_cast<long long>(injections.size()));
      }
    }
  }
  const size_t n_tasks = tasks.size();
  for (size_t column = 0; column < 10; ++column) {
    std::vector<const std::vector<uint64_t>*> sets;
    for (size_t t = 0; t < n_tasks; ++t) sets.push_back(&space.cell_keys[10 * t + column]);
    space.column_capacity.push_back(union_size(sets));
  }
  long long total = 0;
  for (size_t family = 0; family < 5; ++family) {
    std::vector<const std::vector<uint64_t>*> sets;
    for (size_t t = 0; t < n_tasks; ++t) {
      sets.push_back(&space.cell_keys[10 * t + 2 * family]);
      sets.push_back(&space.cell_keys[10 * t + 2 * family + 1]);
    }
    space.family_capacity.push_back(union_size(sets));
    total += space.family_capacity.back();
  }
  // Binary search over counts: lo fits, hi does not (quotas grow with the count, apart from the
  // largest-remainder rounding of a unit; plain_shortfall checks the asked count itself).
  double weight = 0;
  for (double w : space.weights) weight += w;
  if (weight <= 0) return space;  // generate() says why
  long long lo = 0, hi = std::min<long long>(total + 1, INT32_MAX);
  if (plain_shortfall(space, static_cast<int>(hi)).empty()) lo = hi;
  while (hi - lo > 1) {
    const long long mid = lo + (hi - lo) / 2;
    (plain_shortfall(space, static_cast<int>(mid)).empty() ? lo : hi) = mid;
  }
  space.max_count = static_cast<int>(lo);
  return space;
}

std::string plain_shortfall(const PlainSpace& space, int count) {
  const size_t n_tasks = space.tasks.size();
  double weight = 0;
  for (double w : space.weights) weight += w;
  if (n_tasks == 0 || weight <= 0 || count <= 0) return "";
  const std::vector<int> q = apportion_cells(space.weights, n_tasks, count);
  std::vector<long long> column(10, 0);
  for (size_t i = 0; i < q.size(); ++i) column[i % 10] += q[i];
  // Of everything that does not fit, the most oversubscribed (asked / capacity): the family
  // that limits the count, since every quota grows with it alike.
  std::string worst;
  double worst_ratio = 0;
  auto check = [&](long long asked, long long capacity, const std::string& text) {
    if (asked <= capacity) return;
    const double ratio = capacity == 0 ? INFINITY : static_cast<double>(asked) / capacity;
    if (worst.empty() || ratio > worst_ratio) worst = text, worst_ratio = ratio;
  };
  for (size_t family = 0; family < 5; ++family) {
    for (size_t j : {2 * family, 2 * family + 1}) {
      check(column[j], space.column_capacity[j],
            fmt::format("{} asks for {} records, {} distinct plan pairs exist", cell_name(j),
                        column[j], space.column_capacity[j]));
    }
    const long long both = column[2 * family] + column[2 * family + 1];
    check(both, space.family_capacity[family],
          fmt::format("{} and {} ask for {} records, {} distinct plan pairs exist (a plan pair "
                      "serves one record of either)",
                      cell_name(2 * family), cell_name(2 * family + 1), both,
                      space.family_capacity[family]));
  }
  return worst;
}

}  // namespace cohex::generator
