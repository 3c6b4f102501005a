#include "generator/seed_episodes.h"

#include <algorithm>

#include "rules/plan_text.h"

namespace cohex::generator {

using rules::parse_observation_sentence;
using rules::parse_plan_text;
using rules::Pred;

SeedPool build_seed_pool(const std::vector<Triplet>& triplets) {
  SeedPool pool;
  for (const auto& t : triplets) {
    ++pool.records;
    std::string type = t.task_id.substr(0, t.task_id.find('-'));
    std::vector<Action> plan;
    bool ok = true;
    for (const auto& step : t.plan_until_failure) {
      auto a = parse_plan_text(step);
      if (!a) {
        ok = false;
        break;
      }
      plan.push_back(*a);
    }
    if (ok && !plan.empty()) {
      auto& plans = pool.plans[type];
      if (std::find(plans.begin(), plans.end(), plan) == plans.end()) plans.push_back(plan);
    } else {
      ++pool.plans_skipped;
    }
    for (const auto& s : t.observation) {
      auto item = parse_observation_sentence(s);
      if (!item) continue;
      // Sentences about the gripper belong to the observed step, not to the context.
      bool gripper = false;
      for (const auto& f : item->facts) {
        gripper = gripper || f.pred == Pred::kGripperEmpty || f.pred == Pred::kHolding;
      }
      if (gripper) continue;
      item->sentence = s;
      auto& list = pool.sentences[type];
      bool seen = std::any_of(list.begin(), list.end(), [&](const ObservationItem& o) {
        return o.sentence == item->sentence;
      });
      if (!seen) list.push_back(*item);
    }
  }
  return pool;
}

}  // namespace cohex::generator
