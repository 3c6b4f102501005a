#pragma once
// One record of the authors' datasets (RoboFail_generated*.json, CounterFactual_generated.json):
// a graphic explanation (plan until failure + observation at the failure step), a textual
// explanation, and the coherence labels (paper Sec. IV-A).

#include <optional>
#include <string>
#include <vector>

#include "core/json_fields.h"

namespace cohex::data {

/// A (plan, observation, explanation) triplet with its labels.
struct Triplet {
  std::string task_id;  // "<taskType>-<episode>_<...>", e.g. "boilWater-6_..."
  std::vector<std::string> plan_until_failure;  // plan steps up to and including the failure
  std::string action;                           // the action at the failure step
  std::vector<std::string> observation;         // observation sentences at the failure step
  std::string explanation;                      // the textual explanation E^t
  std::string label;                            // triplet label: "E", "N" or "C"
  std::string l_plan_exp;                       // label of the plan pair ("L_plan_exp")
  std::string l_obs_exp;                        // label of the observation pair ("L_obs_exp")
  std::optional<std::string> comment;           // annotator comment (RoboFail); records without one
                                                // are not used for training (paper's script)
  std::optional<Json> srl;                      // semantic role labels ("SRL"), kept verbatim
  Json extra = Json::object();                  // generator fields (failure_type, variant,
                                                // propositions), written after the standard ones
};

}  // namespace cohex::data
