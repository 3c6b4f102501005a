#pragma once
// A small hand-built episode for the explain tests: boil water, failing at step 3 (pick up pot)
// because an egg lies on the pot. Steps 0 and 2 are navigation (no scene change).

#include <array>
#include <string>

#include "core/json_fields.h"
#include "explain/compose.h"
#include "explain/episode.h"

namespace cohex::explain::testdata {

/// Scene-graph JSON with the given edges over a fixed set of nodes.
inline Json graph(const Json& edges, const std::string& pot_state = "empty") {
  return {{"nodes",
           {{{"id", "RobotGripper"},
             {"name", "robot gripper"},
             {"type", "RobotGripper"},
             {"states", Json::array()}},
            {{"id", "Pot"}, {"name", "pot"}, {"type", "Pot"}, {"states", {pot_state, "clean"}}},
            {{"id", "Egg"}, {"name", "egg"}, {"type", "Egg"}, {"states", {"not cracked"}}},
            {{"id", "StoveBurner-1"},
             {"name", "first stove burner"},
             {"type", "StoveBurner"},
             {"states", {"turned off"}}},
            {{"id", "CounterTop-1"},
             {"name", "first countertop"},
             {"type", "CounterTop"},
             {"states", Json::array()}},
            {{"id", "Bowl"}, {"name", "bowl"}, {"type", "Bowl"}, {"states", {"empty"}}},
            {{"id", "Tomato"}, {"name", "tomato"}, {"type", "Tomato"}, {"states", Json::array()}},
            {{"id", "Sink"}, {"name", "sink"}, {"type", "Sink"}, {"states", Json::array()}}}},
          {"edges", edges}};
}

inline Json edge(const std::string& s, const std::string& r, const std::string& t) {
  return {{"source", s}, {"relation", r}, {"target", t}};
}

/// The episode: 0 move to pot, 1 pick up pot (ok), 2 move to stove burner (no change),
/// 3 put pot on stove burner (ok), 4 pick up pot fails: egg on top of pot.
inline Json episode() {
  Json rest = {edge("Bowl", "on_top", "CounterTop-1"), edge("Tomato", "on_top", "CounterTop-1"),
               edge("Tomato", "left_of", "Bowl")};
  Json on_counter = rest;
  on_counter.push_back(edge("Pot", "on_top", "CounterTop-1"));
  Json held = rest;
  held.push_back(edge("Pot", "inside", "RobotGripper"));
  Json on_burner = rest;
  on_burner.push_back(edge("Pot", "on_top", "StoveBurner-1"));
  Json blocked = on_burner;
  blocked.push_back(edge("Egg", "on_top", "Pot"));
  blocked.push_back(edge("Egg", "on_top", "StoveBurner-1"));
  blocked.push_back(edge("Tomato", "beside", "Pot"));
  Json plan = Json::array();
  const char* actions[] = {
      "(navigate_to_obj, Pot)",     "(pick_up, Pot)", "(navigate_to_obj, StoveBurner)",
      "(put_on, Pot, StoveBurner)", "(pick_up, Pot)", "(navigate_to_obj, Sink)"};
  const char* texts[] = {"move to pot",          "pick up pot",
                         "move to stove burner", "put pot on stove burner",
                         "pick up pot",          "move to sink"};
  const char* times[] = {"00:05", "00:13", "00:16", "00:24", "00:27", "00:30"};
  for (int k = 0; k < 6; ++k) {
    Json s = {{"step", k},
              {"action", actions[k]},
              {"text", texts[k]},
              {"time", times[k]},
              {"executed", k <= 4}};
    if (k <= 4) s["ok"] = k != 4;
    if (k == 3) s["resolved"] = "(put_on, Pot, StoveBurner-1)";
    if (k == 2) s["resolved"] = "(navigate_to_obj, StoveBurner-1)";
    plan.push_back(s);
  }
  Json obs = Json::array();
  const Json graphs[] = {graph(on_counter), graph(held), graph(held), graph(on_burner),
                         graph(blocked)};
  for (int k = 0; k < 5; ++k)
    obs.push_back({{"step", k}, {"time", times[k]}, {"graph", graphs[k]}});
  return {{"task_id", "boilWater-test"},
          {"task", "boil water"},
          {"task_type", "boilWater"},
          {"plan", plan},
          {"failure_step", 4},
          {"explained_step", 4},
          {"initial", graph(on_counter)},
          {"observations", obs},
          {"explanation", "The robot could not pick up the pot because an egg was on it."}};
}

/// episode() read by the episode reader, as the tests use it.
inline Episode sample_episode() { return parse_episode(episode(), "test.json: episode 0"); }

/// A classifier that gives every pair the same probabilities P(C), P(E), P(N), labelled by the
/// largest: what a model that has not learnt the task does.
class ConstantClassifier : public PairClassifier {
 public:
  explicit ConstantClassifier(std::array<double, 3> probs) : probs_(probs) {}
  PairLabel classify(const std::string&, const std::string&) override {
    PairLabel out;
    out.probs = probs_;
    size_t top = 0;
    for (size_t k = 1; k < 3; ++k) top = probs_[k] > probs_[top] ? k : top;
    out.label = static_cast<Coherence>(top);
    return out;
  }

 private:
  std::array<double, 3> probs_;
};

}  // namespace cohex::explain::testdata
