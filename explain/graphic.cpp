#include "explain/graphic.h"

#include <algorithm>

#include "core/error.h"
#include "data/pairs.h"
#include "data/triplet.h"
#include "generator/episode.h"
#include "generator/failures.h"

namespace cohex::explain {

namespace {

void check_step(const Episode& ep, int step) {
  if (step < 0 || step >= static_cast<int>(ep.after.size()) ||
      step >= static_cast<int>(ep.plan.size())) {
    throw UserError(ep.source + ": step " + std::to_string(step) + " has no scene graph");
  }
}

// The premises are built by datagen's templates from a triplet, so that they are exactly the
// pairs the classifier was trained on (paper Sec. IV-A).
data::Triplet triplet_for(const Episode& ep) {
  data::Triplet t;
  t.task_id = !ep.task_id.empty() ? ep.task_id : !ep.task_type.empty() ? ep.task_type : ep.task;
  return t;
}

}  // namespace

SubGraph observation_subgraph(const Episode& ep, int step) {
  check_step(ep, step);
  const SceneGraph& g = ep.after[static_cast<size_t>(step)];
  const SceneGraph& before = step == 0 ? ep.initial : ep.after[static_cast<size_t>(step - 1)];
  SubGraph sg;
  sg.step = step;
  sg.held = g.held();
  // As generator::observe: the action's arguments, what the gripper carried into the step and
  // what it holds after it.
  auto add_arg = [&](const std::string& id) {
    if (!id.empty() && g.find(id) &&
        std::find(sg.arguments.begin(), sg.arguments.end(), id) == sg.arguments.end()) {
      sg.arguments.push_back(id);
    }
  };
  for (const auto& id : ep.plan[static_cast<size_t>(step)].arguments) add_arg(id);
  add_arg(before.held());
  add_arg(sg.held);
  generator::GraphFilter f = generator::filter_graph(g.edges, sg.arguments);
  std::set<std::string> shown(sg.arguments.begin(), sg.arguments.end());
  shown.insert(f.support_neighbours.begin(), f.support_neighbours.end());
  shown.insert(f.spatial_neighbours.begin(), f.spatial_neighbours.end());
  for (const auto& n : g.nodes) {
    if (shown.count(n.id)) sg.nodes.push_back(n.id);
  }
  // Sentences in generator::observe's order: the gripper, the states, the edges, then the bare
  // names of arguments nothing else mentions.
  sg.sentences.push_back(sg.held.empty() ? "nothing is inside robot gripper"
                                         : g.find(sg.held)->name + " is inside robot gripper");
  std::set<std::string> mentioned;
  for (const auto& n : g.nodes) {
    if (!shown.count(n.id)) continue;
    std::string s = generator::state_sentence(n.name, n.states);
    if (s.empty()) continue;
    sg.sentences.push_back(s);
    mentioned.insert(n.id);
  }
  for (const auto& e : g.edges) {
    if (e.target == rules::kGripperId && e.source == sg.held) {
      sg.edges.push_back(e);
      continue;
    }
    // The paper's filter states the edges that touch an argument (generator::shows_edge); an
    // edge between two neighbours ("potato on top of plate", both inside the microwave) is
    // kept too, so that the picture of the step is not missing a relation it shows
    // both ends of. Training pairs keep the paper's filter (generator::observe).
    if (e.target == rules::kGripperId || !shown.count(e.source) || !shown.count(e.target)) {
      continue;
    }
    sg.edges.push_back(e);
    // Node names in datagen-written graphs are rules::display_name of the id, which
    // edge_sentence uses too.
    std::string s = generator::edge_sentence(e, false);
    sg.sentences.push_back(s);
    mentioned.insert(e.source);
    mentioned.insert(e.target);
  }
  for (const auto& id : sg.arguments) {
    if (!mentioned.count(id) && id != sg.held) sg.sentences.push_back(g.find(id)->name);
  }
  // The gripper is always part of the observation ("nothing is inside robot gripper").
  if (g.find(rules::kGripperId) &&
      std::find(sg.nodes.begin(), sg.nodes.end(), rules::kGripperId) == sg.nodes.end()) {
    sg.nodes.insert(sg.nodes.begin(), rules::kGripperId);
  }
  return sg;
}

std::string plan_premise(const Episode& ep, int step) {
  check_step(ep, step);
  data::Triplet t = triplet_for(ep);
  for (int k = 0; k <= step; ++k)
    t.plan_until_failure.push_back(ep.plan[static_cast<size_t>(k)].text);
  return data::plan_premise(t);
}

std::string observation_premise(const Episode& ep, int step) {
  data::Triplet t = triplet_for(ep);
  t.action = ep.plan[static_cast<size_t>(step)].text;
  t.observation = observation_subgraph(ep, step).sentences;
  return data::observation_premise(t);
}

std::vector<int> key_frames(const Episode& ep) {
  std::vector<int> out;
  for (size_t j = 0; j < ep.after.size(); ++j) {
    const SceneGraph& before = j == 0 ? ep.initial : ep.after[j - 1];
    if (ep.after[j] != before) out.push_back(static_cast<int>(j));
  }
  return out;
}

std::string template_text(const Episode& ep, int step) {
  check_step(ep, step);
  const PlanStep& s = ep.plan[static_cast<size_t>(step)];
  return generator::refinement_template(ep.task, s.text,
                                        s.time.empty() ? "step " + std::to_string(step) : s.time);
}

}  // namespace cohex::explain
