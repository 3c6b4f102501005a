#pragma once
// `--seed-episodes`: plans and observations sampled from a RoboFail JSON,
// as the paper built its counterfactual data from RoboFail episodes. Plan steps ("Move to
// mug", "Pour liquid from mug into sink", "put pot on fourth stove burner") are parsed back
// into actions and observation sentences ("mug (filled with water and clean)", "sink on the
// left of sofa") into propositions; the generator runs seed plans in the task's scenes and uses
// seed sentences as the context its observations carry.

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "data/triplet.h"
#include "generator/episode.h"
#include "rules/actions.h"
#include "rules/plan_text.h"

namespace cohex::generator {

using data::Triplet;

/// What a RoboFail file offers, per task type (the task_id prefix).
struct SeedPool {
  std::map<std::string, std::vector<std::vector<Action>>> plans;  // distinct parsed plans
  std::map<std::string, std::vector<ObservationItem>> sentences;  // distinct parsed sentences
  int records = 0;                                                // records read
  int plans_skipped = 0;  // plans with a step that could not be parsed
};

/// Collects the parsable plans and sentences of `triplets` (a RoboFail file).
SeedPool build_seed_pool(const std::vector<Triplet>& triplets);

}  // namespace cohex::generator
