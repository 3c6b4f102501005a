// A generated record as an episode (`cohex datagen --episodes`): the whole plan, the scene graph
// after every step and the ground truth `cohex explain` scores against (the text's, its plan and
// scene parts' and the template's verdicts). The records themselves are generator.cpp's.

#include "core/labels.h"
#include "generator/generator.h"

namespace cohex::generator {

using rules::format_clock;
using rules::plan_text;
using rules::Pred;
using rules::step_seconds;
using rules::to_thor;

std::vector<Triplet> triplets_of(const std::vector<GeneratedRecord>& records) {
  std::vector<Triplet> out;
  out.reserve(records.size());
  for (const auto& r : records) out.push_back(r.triplet);
  return out;
}

namespace {

// The generator's verdict on the paper's template ("… unable to perform [ACTION] at [TIME]",
// the claim failed(A) of the failed step A) against the plan until the failure and the whole
// observed sub-graph at the failure step: what `cohex explain` presents when it replaces a text.
// N when the run did not fail. The template is true of the run, but the graphic need not show it
// (a navigation that fails leaves no trace in the scene graph): then it is ⊭, not ⊨.
Coherence template_verdict(const Episode& ep) {
  const int i = ep.failure_step;
  if (i < 0 || i >= static_cast<int>(ep.steps.size())) return Coherence::kN;
  const EpisodeStep& s = ep.steps[static_cast<size_t>(i)];
  ObservationOptions whole;  // every neighbour, in edge order, read forwards: the graphic's
  whole.max_support_neighbours = 1 << 20;
  whole.max_spatial_neighbours = 1 << 20;
  whole.inverse_phrasing = 0;
  whole.shuffle = false;
  Rng rng(0);
  const auto items = observe(s.after, s.resolved, s.carried, whole, &rng);
  Proposition failed;
  failed.pred = Pred::kFailed;
  failed.actions = {s.resolved};
  const auto [plan_v, obs_v] = label_record(ep, i, items, {failed});
  return compose({plan_v.label, obs_v.label});
}

}  // namespace

Json episode_json(const GeneratedRecord& r, bool continue_after_failure) {
  // A copy: the record's episode (up to the failure) is what its labels were computed on.
  Episode ep = r.injection.episode;
  if (continue_after_failure) generator::continue_after_failure(&ep);
  Json plan = Json::array();
  int clock = 5;
  for (size_t k = 0; k < ep.plan.size(); ++k) {
    Json step = {{"step", k},
                 {"action", to_thor(ep.plan[k])},
                 {"text", plan_text(ep.plan[k])},
                 {"time", format_clock(clock)},
                 {"executed", k < ep.steps.size()}};
    if (k < ep.steps.size()) {
      // Arguments as the scene resolved them ("CounterTop" -> "CounterTop-1"): the graph's ids.
      step["resolved"] = to_thor(ep.steps[k].resolved);
      step["ok"] = ep.steps[k].ok;
      if (!ep.steps[k].ok) step["reason"] = ep.steps[k].reason;
    }
    clock += step_seconds(ep.plan[k].kind);
    plan.push_back(step);
  }
  Json observations = Json::array();
  for (size_t k = 0; k < ep.steps.size(); ++k) {
    observations.push_back({{"step", k},
                            {"time", format_clock(ep.steps[k].time_s)},
                            {"graph", ep.steps[k].after.to_json()}});
  }
  const Triplet& t = r.triplet;
  return {{"task_id", t.task_id},
          {"task", r.task->name},
          {"task_type", r.task->task_type},
          {"scene_variant", r.scene_variant},
          {"plan", plan},
          {"failure_step", ep.failure_step},
          {"explained_step", r.injection.explained_step},
          {"fault", r.injection.fault.to_json()},
          {"initial", ep.initial.to_json()},
          {"observations", observations},
          {"explanation", t.explanation},
          {"failure_type", t.extra.value("failure_type", "")},
          {"variant", t.extra.value("variant", "")},
          {"label", t.label},
          {"L_plan_exp", t.l_plan_exp},
          {"L_obs_exp", t.l_obs_exp},
          // The ground truth `cohex explain --all` scores its answers against: the generator's
          // verdicts on the text (the whole graphic and each part) and on the template.
          {"expected",
           {{"text", t.label},
            {"plan", t.l_plan_exp},
            {"scene", t.l_obs_exp},
            {"template", to_string(template_verdict(r.injection.episode))}}},
          {"observation", t.observation},
          {"propositions", t.extra.value("propositions", Json::object())}};
}

}  // namespace cohex::generator
