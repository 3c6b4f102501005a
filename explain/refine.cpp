#include "explain/refine.h"

#include <algorithm>
#include <cstdlib>

#include "explain/graphic.h"

namespace cohex::explain {

std::vector<int> search_order(const std::vector<int>& candidates, int failure) {
  std::vector<int> out;
  for (int j : candidates) {
    if (j != failure && std::find(out.begin(), out.end(), j) == out.end()) out.push_back(j);
  }
  // The failure's cause is most often just before it (a grasp that failed, an object that
  // fell), so the nearest key frames are tried first.
  std::stable_sort(out.begin(), out.end(), [&](int a, int b) {
    int da = std::abs(a - failure), db = std::abs(b - failure);
    return da != db ? da < db : a < b;
  });
  return out;
}

namespace {

std::string step_name(const char* part, int step) {
  return std::string(part) + std::to_string(step);
}

class Runner {
 public:
  Runner(const Episode& ep, PairClassifier& cls, const RefineOptions& opt, ExplanationResult* res)
      : ep_(ep), cls_(cls), opt_(opt), res_(*res) {}

  // (E^π_j, E^t) and (E^{O_j}, E^t), composed with early stopping (Sec. III-B).
  const StepCheck& check(int step, const std::string& text, const std::string& phase) {
    Explanation plan{step_name("E^pi_", step), plan_premise(ep_, step)};
    Explanation obs{step_name("E^O_", step), observation_premise(ep_, step)};
    Explanation t{"E^t", text};
    return record(step, text, phase, compose_graphic_text(cls_, plan, obs, t));
  }

  // The key-frame search for `text` (Sec. III-C, ⊭ case). True when it found an explanation.
  bool search(const std::string& text, const std::string& phase, const std::string& how) {
    const int i = res_.failure_step;
    std::vector<int> candidates;
    for (int j = 0; j < static_cast<int>(ep_.after.size()); ++j) {
      bool key =
          std::find(res_.key_frames.begin(), res_.key_frames.end(), j) != res_.key_frames.end();
      if (key || !opt_.key_frames_only) {
        candidates.push_back(j);
      } else if (j != i &&
                 std::find(res_.skipped.begin(), res_.skipped.end(), j) == res_.skipped.end()) {
        res_.skipped.push_back(j);
      }
    }
    std::vector<int> order = search_order(candidates, i);
    std::vector<size_t> checks;
    for (int j : order) {
      if (std::find(res_.searched.begin(), res_.searched.end(), j) == res_.searched.end()) {
        res_.searched.push_back(j);
      }
      const StepCheck& c = check(j, text, phase);
      checks.push_back(res_.checks.size() - 1);
      if (c.composition.verdict == Coherence::kE) {
        present(j, "plan+observation", text, how, c.composition.classified);
        return true;
      }
    }
    if (!opt_.fallback_single) return false;
    // Fallback: one graphic part alone supports the text (the other one contradicted it, or
    // the composition stopped before classifying it).
    for (size_t k = 0; k < order.size(); ++k) {
      const int j = order[k];
      const Composition comp = res_.checks[checks[k]].composition;
      const Classified& plan = comp.classified.at(0);
      if (plan.result.label == Coherence::kE) {
        present(j, "plan", text, "fallback", {plan});
        return true;
      }
      Classified obs;
      if (comp.classified.size() > 1) {
        obs = comp.classified[1];
      } else {
        Explanation o{step_name("E^O_", j), observation_premise(ep_, j)};
        Explanation t{"E^t", text};
        const StepCheck& c =
            record(j, text, "fallback", compose_comparisons(cls_, {o, t}, {{0, 1}}));
        obs = c.composition.classified.at(0);
      }
      if (obs.result.label == Coherence::kE) {
        present(j, "observation", text, "fallback", {obs});
        return true;
      }
    }
    return false;
  }

  void present(int step,
               const std::string& graphic,
               const std::string& text,
               const std::string& how,
               const std::vector<Classified>& classified) {
    Refined r;
    r.step = step;
    r.graphic = graphic;
    r.text = text;
    r.how = how;
    r.verdict = Coherence::kE;
    for (const auto& c : classified) {
      if (c.result.label == Coherence::kE) r.support.push_back(c);
    }
    res_.refined = r;
  }

 private:
  const StepCheck& record(int step,
                          const std::string& text,
                          const std::string& phase,
                          Composition comp) {
    res_.classifications += static_cast<int>(comp.classified.size());
    res_.checks.push_back({step, phase, text, std::move(comp)});
    return res_.checks.back();
  }

  const Episode& ep_;
  PairClassifier& cls_;
  const RefineOptions& opt_;
  ExplanationResult& res_;
};

std::string steps_list(const std::vector<int>& steps) {
  std::string s;
  for (size_t k = 0; k < steps.size(); ++k) s += (k ? ", " : "") + std::to_string(steps[k]);
  return s;
}

std::string search_failure(const ExplanationResult& r, const std::string& what) {
  if (r.searched.empty()) {
    return what +
           "; no other key frame to search (the scene graph changes only at the failure "
           "step" +
           (r.skipped.empty() ? "" : "; steps " + steps_list(r.skipped) + " change nothing") + ")";
  }
  std::string frames = r.searched.size() == 1
                           ? "the only other key frame (step " + steps_list(r.searched) + ")"
                           : "none of the " + std::to_string(r.searched.size()) +
                                 " key frames searched (steps " + steps_list(r.searched) + ")";
  return what + "; " + (r.searched.size() == 1 ? "neither " : "") + frames +
         (r.searched.size() == 1 ? " nor a part of it alone supports it"
                                 : " has a graphic that supports it, together or one part alone");
}

}  // namespace

ExplanationResult explain_episode(const Episode& ep,
                                  PairClassifier& classifier,
                                  const RefineOptions& options) {
  ExplanationResult res;
  res.failure_step = ep.failure_step;
  res.key_frames = key_frames(ep);
  res.base_text = ep.explanation;
  Runner run(ep, classifier, options, &res);
  const int i = ep.failure_step;
  const StepCheck& base = run.check(i, ep.explanation, "base");
  res.base_verdict = base.composition.verdict;
  switch (res.base_verdict) {
    case Coherence::kE:
      run.present(i, "plan+observation", ep.explanation, "kept", base.composition.classified);
      break;
    case Coherence::kN:
      if (!run.search(ep.explanation, "search", "key-frame search")) {
        res.reason = search_failure(
            res, "the text is not supported (⊭) by the graphic of the failure step " +
                     std::to_string(i));
      }
      break;
    case Coherence::kC: {
      // Sec. III-C: a contradicted text is replaced by the template, filled from the episode.
      std::string t = template_text(ep, i);
      res.template_text = t;
      const StepCheck& c = run.check(i, t, "template");
      if (c.composition.verdict == Coherence::kE) {
        run.present(i, "plan+observation", t, "template", c.composition.classified);
      } else if (c.composition.verdict == Coherence::kC) {
        res.reason = "the text is contradicted (⊥) by the graphic of the failure step " +
                     std::to_string(i) + ", and so is the template text that replaced it";
      } else if (!run.search(t, "template-search", "template + key-frame search")) {
        res.reason = search_failure(
            res, "the text is contradicted (⊥) at the failure step " + std::to_string(i) +
                     " and the template text that replaced it is not supported (⊭) there");
      }
      break;
    }
  }
  return res;
}

namespace {

OrderedJson classified_json(const Classified& c) {
  return {
      {"premise_name", c.premise_name},
      {"hypothesis_name", c.hypothesis_name},
      {"premise", c.premise},
      {"hypothesis", c.hypothesis},
      {"label", to_string(c.result.label)},
      {"symbol", coherence_symbol(c.result.label)},
      {"model_label", c.result.model_label},
      {"probs", {{"C", c.result.probs[0]}, {"E", c.result.probs[1]}, {"N", c.result.probs[2]}}}};
}

}  // namespace

OrderedJson result_json(const Episode& ep, const ExplanationResult& r) {
  const int i = r.failure_step;
  const PlanStep& fs = ep.plan[static_cast<size_t>(i)];
  OrderedJson checks = OrderedJson::array();
  for (const auto& c : r.checks) {
    OrderedJson cls = OrderedJson::array();
    for (const auto& k : c.composition.classified) cls.push_back(classified_json(k));
    checks.push_back({{"step", c.step},
                      {"phase", c.phase},
                      {"text", c.text},
                      {"verdict", to_string(c.composition.verdict)},
                      {"symbol", coherence_symbol(c.composition.verdict)},
                      {"planned", c.composition.planned},
                      {"stopped_early", c.composition.stopped_early},
                      {"classifications", cls}});
  }
  OrderedJson doc;
  doc["episode"] = {{"source", ep.source},
                    {"task_id", ep.task_id},
                    {"task", ep.task},
                    {"failure_type", ep.failure_type},
                    {"variant", ep.variant},
                    {"failure_step", i},
                    {"explained_step", ep.explained_step},
                    {"failure_action", fs.text},
                    {"failure_time", fs.time}};
  std::string action = r.base_verdict == Coherence::kE   ? "kept as it is"
                       : r.base_verdict == Coherence::kN ? "searched other key frames"
                                                         : "replaced the text by the template";
  doc["base"] = {{"step", i},
                 {"text", r.base_text},
                 {"verdict", to_string(r.base_verdict)},
                 {"symbol", coherence_symbol(r.base_verdict)},
                 {"action", action}};
  doc["template"] = r.template_text ? OrderedJson(*r.template_text) : OrderedJson(nullptr);
  doc["key_frames"] = r.key_frames;
  doc["searched"] = r.searched;
  doc["skipped"] = r.skipped;
  doc["checks"] = checks;
  doc["classifications"] = r.classifications;
  if (r.refined) {
    const Refined& f = *r.refined;
    const PlanStep& s = ep.plan[static_cast<size_t>(f.step)];
    OrderedJson support = OrderedJson::array();
    for (const auto& c : f.support) support.push_back(classified_json(c));
    doc["refined"] = {{"step", f.step},
                      {"time", s.time},
                      {"action", s.text},
                      {"graphic", f.graphic},
                      {"text", f.text},
                      {"how", f.how},
                      {"verdict", to_string(f.verdict)},
                      {"symbol", coherence_symbol(f.verdict)},
                      {"support", support}};
    doc["final"] = {{"found", true}, {"verdict", "E"}, {"reason", nullptr}};
  } else {
    doc["refined"] = nullptr;
    doc["final"] = {{"found", false}, {"verdict", to_string(r.base_verdict)}, {"reason", r.reason}};
  }
  return doc;
}

}  // namespace cohex::explain
