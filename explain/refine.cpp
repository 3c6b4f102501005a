#include "explain/refine.h"

#include <algorithm>
#include <array>
#include <cstdlib>
#include <map>
#include <tuple>
#include <utility>

#include "core/error.h"
#include "explain/graphic.h"

namespace cohex::explain {

namespace {

// A name from a table of (value, name) pairs, the one place each enumeration is spelt.
template <typename E, size_t N>
const char* name_in(const std::pair<E, const char*> (&table)[N], E value) {
  for (const auto& [v, name] : table) {
    if (v == value) return name;
  }
  return "";
}

const std::pair<CheckPhase, const char*> kPhaseNames[] = {
    {CheckPhase::kBase, "base"},
    {CheckPhase::kSearch, "search"},
    {CheckPhase::kTemplate, "template"},
    {CheckPhase::kTemplateSearch, "template-search"},
    {CheckPhase::kSinglePart, "single-part"},
};

const std::pair<GraphicParts, const char*> kGraphicNames[] = {
    {GraphicParts::kPlanAndObservation, "plan+observation"},
    {GraphicParts::kPlan, "plan"},
    {GraphicParts::kObservation, "observation"},
};

const std::pair<Resolution, const char*> kResolutionNames[] = {
    {Resolution::kKept, "kept"},
    {Resolution::kKeyFrameSearch, "key-frame search"},
    {Resolution::kSinglePart, "single part"},
    {Resolution::kTemplate, "template"},
    {Resolution::kTemplateSearch, "template + key-frame search"},
    {Resolution::kTemplateSinglePart, "template single part"},
    {Resolution::kTemplateFallback, "template fallback"},
};

const std::pair<Outcome, const char*> kOutcomeNames[] = {
    {Outcome::kAsGiven, "as_given"},       {Outcome::kAfterSearch, "after_search"},
    {Outcome::kByTemplate, "by_template"}, {Outcome::kUncertain, "uncertain"},
    {Outcome::kFallback, "fallback"},
};

}  // namespace

const char* to_string(CheckPhase phase) { return name_in(kPhaseNames, phase); }
const char* to_string(GraphicParts parts) { return name_in(kGraphicNames, parts); }
const char* to_string(Resolution how) { return name_in(kResolutionNames, how); }
const char* to_string(Outcome outcome) { return name_in(kOutcomeNames, outcome); }

const std::vector<Outcome>& all_outcomes() {
  static const std::vector<Outcome> kAll = [] {
    std::vector<Outcome> all;
    for (const auto& entry : kOutcomeNames) all.push_back(entry.first);
    return all;
  }();
  return kAll;
}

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

double label_margin(const PairLabel& label) {
  std::array<double, 3> p = label.probs;
  std::sort(p.begin(), p.end());
  return p[2] - p[1];
}

namespace {

std::string step_name(const char* part, int step) {
  return std::string(part) + std::to_string(step);
}

// The same (premise, hypothesis) pair comes back in the search: the plan premise of every
// searched step is E^π_i, checked against the same text. A model is deterministic, so it is
// asked once.
class MemoClassifier : public PairClassifier {
 public:
  explicit MemoClassifier(PairClassifier& inner) : inner_(inner) {}
  PairLabel classify(const std::string& premise, const std::string& hypothesis) override {
    return classify_premise(premise, hypothesis, PremiseKind::kOther);
  }
  PairLabel classify_premise(const std::string& premise,
                             const std::string& hypothesis,
                             PremiseKind kind) override {
    auto key = std::make_tuple(premise, hypothesis, kind);
    auto it = memo_.find(key);
    if (it != memo_.end()) return it->second;
    ++calls;
    return memo_[key] = inner_.classify_premise(premise, hypothesis, kind);
  }
  int calls = 0;

 private:
  PairClassifier& inner_;
  std::map<std::tuple<std::string, std::string, PremiseKind>, PairLabel> memo_;
};

// The largest margin among the labels that carry `verdict` (-1 when none does).
double verdict_margin(const std::vector<Classified>& classified, Coherence verdict) {
  double best = -1;
  for (const auto& c : classified) {
    if (c.result.label == verdict) best = std::max(best, label_margin(c.result));
  }
  return best;
}

class Runner {
 public:
  Runner(const Episode& ep, PairClassifier& cls, const RefineOptions& opt, ExplanationResult* res)
      : ep_(ep), memo_(cls), opt_(opt), res_(*res) {}

  // (E^π_i, E^t) and (E^{O_j}, E^t), composed with early stopping (Sec. III-B). The plan
  // premise is the plan up to the failure whatever step's observation is checked.
  const StepCheck& check(int step, const std::string& text, CheckPhase phase) {
    const int i = res_.failure_step;
    Explanation plan{step_name("E^pi_", i), plan_premise(ep_, i)};
    Explanation obs{step_name("E^O_", step), observation_premise(ep_, step)};
    Explanation t{"E^t", text};
    return record(step, text, phase, compose_graphic_text(memo_, plan, obs, t));
  }

  bool coherent(const StepCheck& c) const {
    return c.composition.verdict == Coherence::kE && c.certain;
  }

  // The key-frame search for `text` (Sec. III-C, ⊭ case), then the single-part fallback. True
  // when it presented an explanation. `at_failure` is the check of `text` at step i.
  bool search(const std::string& text,
              size_t at_failure,
              CheckPhase phase,
              Resolution how,
              Resolution single_how,
              Outcome outcome) {
    std::vector<int> order = search_order(candidates(), res_.failure_step);
    if (opt_.max_attempts > 0 && static_cast<int>(order.size()) > opt_.max_attempts) {
      order.resize(static_cast<size_t>(opt_.max_attempts));
    }
    std::vector<size_t> checks;
    for (int j : order) {
      if (std::find(res_.searched.begin(), res_.searched.end(), j) == res_.searched.end()) {
        res_.searched.push_back(j);
      }
      const StepCheck& c = check(j, text, phase);
      checks.push_back(res_.checks.size() - 1);
      if (coherent(c)) {
        present(c, GraphicParts::kPlanAndObservation, how, outcome);
        return true;
      }
    }
    if (!opt_.fallback_single) return false;
    // One graphic part alone supports the text while the other contradicts it (or the
    // composition stopped before classifying it): first the plan, the same at every step,
    // then the observations in search order.
    const StepCheck base = res_.checks[at_failure];
    const Classified& plan = base.composition.classified.at(0);
    if (plan.result.label == Coherence::kE && label_margin(plan.result) >= opt_.min_margin) {
      present_part(base.step, text, GraphicParts::kPlan, plan, single_how, outcome);
      return true;
    }
    for (size_t k = 0; k < order.size(); ++k) {
      const int j = order[k];
      const Composition comp = res_.checks[checks[k]].composition;
      Classified obs;
      if (comp.classified.size() > 1) {
        obs = comp.classified[1];
      } else {
        Explanation o{step_name("E^O_", j), observation_premise(ep_, j)};
        Explanation t{"E^t", text};
        const StepCheck& c =
            record(j, text, CheckPhase::kSinglePart, compose_comparisons(memo_, {o, t}, {{0, 1}}));
        obs = c.composition.classified.at(0);
      }
      if (obs.result.label == Coherence::kE && label_margin(obs.result) >= opt_.min_margin) {
        present_part(j, text, GraphicParts::kObservation, obs, single_how, outcome);
        return true;
      }
    }
    return false;
  }

  void present(const StepCheck& c, GraphicParts graphic, Resolution how, Outcome outcome) {
    Refined r;
    r.step = c.step;
    r.plan_step = res_.failure_step;
    r.graphic = graphic;
    r.text = c.text;
    r.how = how;
    r.verdict = c.composition.verdict;
    r.coherent = coherent(c);
    r.outcome = r.coherent                                 ? outcome
                : r.verdict == Coherence::kE && !c.certain ? Outcome::kUncertain
                                                           : Outcome::kFallback;
    r.margin = verdict_margin(c.composition.classified, r.verdict);
    for (const auto& k : c.composition.classified) {
      if (k.result.label == r.verdict) r.support.push_back(k);
    }
    res_.refined = r;
  }

  int model_calls() const { return memo_.calls; }

 private:
  std::vector<int> candidates() {
    const int i = res_.failure_step;
    std::vector<int> out;
    for (int j = 0; j < static_cast<int>(ep_.after.size()); ++j) {
      if (j > i && !opt_.search_after_failure) break;
      bool key =
          std::find(res_.key_frames.begin(), res_.key_frames.end(), j) != res_.key_frames.end();
      if (key || !opt_.key_frames_only) {
        out.push_back(j);
      } else if (j != i &&
                 std::find(res_.skipped.begin(), res_.skipped.end(), j) == res_.skipped.end()) {
        res_.skipped.push_back(j);
      }
    }
    return out;
  }

  void present_part(int step,
                    const std::string& text,
                    GraphicParts graphic,
                    const Classified& part,
                    Resolution how,
                    Outcome outcome) {
    Refined r;
    r.step = step;
    r.plan_step = res_.failure_step;
    r.graphic = graphic;
    r.text = text;
    r.how = how;
    r.outcome = outcome;
    r.margin = label_margin(part.result);
    r.support = {part};
    res_.refined = r;
  }

  const StepCheck& record(int step, const std::string& text, CheckPhase phase, Composition comp) {
    res_.classifications += static_cast<int>(comp.classified.size());
    StepCheck c{step, res_.failure_step, phase, text, std::move(comp)};
    c.margin = verdict_margin(c.composition.classified, c.composition.verdict);
    c.certain = c.margin >= opt_.min_margin;
    res_.checks.push_back(std::move(c));
    return res_.checks.back();
  }

  const Episode& ep_;
  MemoClassifier memo_;
  const RefineOptions& opt_;
  ExplanationResult& res_;
};

std::string steps_list(const std::vector<int>& steps) {
  std::string s;
  for (size_t k = 0; k < steps.size(); ++k) s += (k ? ", " : "") + std::to_string(steps[k]);
  return s;
}

std::string search_failure(const ExplanationResult& r) {
  if (r.searched.empty()) {
    return "no other key frame to search (the scene graph changes only at the failure step" +
           (r.skipped.empty() ? std::string()
                              : "; steps " + steps_list(r.skipped) + " change nothing") +
           ")";
  }
  std::string frames = r.searched.size() == 1
                           ? "the only other key frame (step " + steps_list(r.searched) + ")"
                           : "none of the " + std::to_string(r.searched.size()) +
                                 " key frames searched (steps " + steps_list(r.searched) + ")";
  return (r.searched.size() == 1 ? "neither " : "") + frames +
         (r.searched.size() == 1 ? " nor a part of it alone supports it"
                                 : " has a graphic that supports it, together or one part alone");
}

// Which graphic part contradicts the text of `c`: "the plan", "the observation of step j" or
// both (the composition stops at the first ⊥, so mostly one).
std::string contradicting_parts(const StepCheck& c) {
  std::vector<std::string> parts;
  for (const auto& k : c.composition.classified) {
    if (k.result.label != Coherence::kC) continue;
    const PremiseKind kind = premise_kind_of(k.premise_name);
    parts.push_back(kind == PremiseKind::kPlan ? "the plan"
                    : kind == PremiseKind::kObservation
                        ? "the observation of step " + std::to_string(c.step)
                        : k.premise_name);
  }
  std::string out;
  for (size_t k = 0; k < parts.size(); ++k) out += (k ? " and " : "") + parts[k];
  return out;
}

std::string verdict_phrase(const StepCheck& c) {
  if (!c.certain) return "judged with too small a margin";
  switch (c.composition.verdict) {
    case Coherence::kE:
      return "supported (⊨)";
    case Coherence::kN:
      return "not supported (⊭)";
    case Coherence::kC:
      return "contradicted (⊥) by " + contradicting_parts(c);
  }
  return "";
}

}  // namespace

ExplanationResult explain_episode(const Episode& ep,
                                  PairClassifier& classifier,
                                  const RefineOptions& options) {
  if (!(options.min_margin >= 0 && options.min_margin <= 1)) {
    throw UserError("--min-margin must be in [0, 1], got " + std::to_string(options.min_margin));
  }
  if (options.max_attempts < 0) throw UserError("--attempts must be 0 (all) or positive");
  ExplanationResult res;
  res.failure_step = ep.failure_step;
  res.key_frames = key_frames(ep);
  res.base_text = ep.explanation;
  res.min_margin = options.min_margin;
  Runner run(ep, classifier, options, &res);
  const int i = ep.failure_step;
  const std::string at_i = " at the failure step " + std::to_string(i);
  const StepCheck& base = run.check(i, ep.explanation, CheckPhase::kBase);
  res.base_verdict = base.composition.verdict;
  res.base_certain = base.certain;
  res.base_margin = base.margin;
  std::string why = "the text is " + verdict_phrase(base) + at_i;
  auto done = [&] {
    res.model_calls = run.model_calls();
    return res;
  };
  if (run.coherent(base)) {
    run.present(base, GraphicParts::kPlanAndObservation, Resolution::kKept, Outcome::kAsGiven);
    return done();
  }
  // A firm ⊥ replaces the text at once (Sec. III-C); a ⊭ or an uncertain verdict searches the
  // other key frames for a graphic that supports it first.
  if (!(base.composition.verdict == Coherence::kC && base.certain)) {
    if (run.search(ep.explanation, 0, CheckPhase::kSearch, Resolution::kKeyFrameSearch,
                   Resolution::kSinglePart, Outcome::kAfterSearch)) {
      return done();
    }
    why += "; " + search_failure(res);
  }
  const std::string t = template_text(ep, i);
  res.template_text = t;
  const size_t template_check = res.checks.size();
  const StepCheck& c = run.check(i, t, CheckPhase::kTemplate);
  if (run.coherent(c)) {
    run.present(c, GraphicParts::kPlanAndObservation, Resolution::kTemplate, Outcome::kByTemplate);
    return done();
  }
  why += "; the template is " + verdict_phrase(c) + " there";
  const bool firm_c = c.composition.verdict == Coherence::kC && c.certain;
  const size_t searched_before = res.searched.size();
  if (!firm_c &&
      run.search(t, template_check, CheckPhase::kTemplateSearch, Resolution::kTemplateSearch,
                 Resolution::kTemplateSinglePart, Outcome::kByTemplate)) {
    return done();
  }
  if (!firm_c && res.searched.size() > searched_before) {
    why += " and at the key frames searched";
  }
  // The safe fallback: the template at the failure step, with the classifier's verdict on it.
  // Not coherent (checked above), so present() names the outcome uncertain or fallback.
  run.present(res.checks[template_check], GraphicParts::kPlanAndObservation,
              Resolution::kTemplateFallback, Outcome::kFallback);
  res.reason = why;
  return done();
}

namespace {

// A model's label carries its probabilities; a rule label carries the rule's reason instead.
OrderedJson classified_json(const Classified& c) {
  OrderedJson out = {{"premise_name", c.premise_name},
                     {"hypothesis_name", c.hypothesis_name},
                     {"premise", c.premise},
                     {"hypothesis", c.hypothesis},
                     {"label", to_string(c.result.label)},
                     {"symbol", coherence_symbol(c.result.label)},
                     {"source", to_string(c.result.source)}};
  if (c.result.source == LabelSource::kRules) {
    out["rule_reason"] = c.result.rule_reason;
    return out;
  }
  out["model_label"] = c.result.model_label;
  out["probs"] = {{"C", c.result.probs[0]}, {"E", c.result.probs[1]}, {"N", c.result.probs[2]}};
  return out;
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
                      {"phase", to_string(c.phase)},
                      {"text", c.text},
                      {"plan_premise", c.phase == CheckPhase::kSinglePart
                                           ? OrderedJson(nullptr)
                                           : OrderedJson("E^pi_" + std::to_string(c.plan_step))},
                      {"observation_premise", "E^O_" + std::to_string(c.step)},
                      {"verdict", to_string(c.composition.verdict)},
                      {"symbol", coherence_symbol(c.composition.verdict)},
                      {"certain", c.certain},
                      {"margin", c.margin},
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
                    {"steps_observed", static_cast<int>(ep.after.size())},
                    {"failure_action", fs.text},
                    {"failure_time", fs.time}};
  std::string action = !r.base_certain                   ? "uncertain: searched other key frames"
                       : r.base_verdict == Coherence::kE ? "kept as it is"
                       : r.base_verdict == Coherence::kN ? "searched other key frames"
                                                         : "replaced the text by the template";
  doc["base"] = {{"step", i},
                 {"text", r.base_text},
                 {"verdict", to_string(r.base_verdict)},
                 {"symbol", coherence_symbol(r.base_verdict)},
                 {"certain", r.base_certain},
                 {"margin", r.base_margin},
                 {"min_margin", r.min_margin},
                 {"action", action}};
  doc["template"] = r.template_text ? OrderedJson(*r.template_text) : OrderedJson(nullptr);
  doc["key_frames"] = r.key_frames;
  doc["searched"] = r.searched;
  doc["skipped"] = r.skipped;
  doc["checks"] = checks;
  doc["classifications"] = r.classifications;
  doc["model_calls"] = r.model_calls;
  if (r.refined) {
    const Refined& f = *r.refined;
    const PlanStep& s = ep.plan[static_cast<size_t>(f.step)];
    OrderedJson support = OrderedJson::array();
    for (const auto& c : f.support) support.push_back(classified_json(c));
    doc["refined"] = {{"step", f.step},
                      {"plan_step", f.plan_step},
                      {"time", s.time},
                      {"action", s.text},
                      {"graphic", to_string(f.graphic)},
                      {"text", f.text},
                      {"how", to_string(f.how)},
                      {"outcome", to_string(f.outcome)},
                      {"fallback", f.how == Resolution::kTemplateFallback},
                      {"verdict", to_string(f.verdict)},
                      {"symbol", coherence_symbol(f.verdict)},
                      {"margin", f.margin},
                      {"support", support}};
  } else {
    doc["refined"] = nullptr;
  }
  const bool coherent = r.refined && r.refined->coherent;
  doc["final"] = {
      {"presented", r.refined.has_value()},
      {"coherent", coherent},
      {"outcome", r.refined ? OrderedJson(to_string(r.refined->outcome)) : OrderedJson(nullptr)},
      {"verdict", to_string(r.refined ? r.refined->verdict : r.base_verdict)},
      {"reason", coherent ? OrderedJson(nullptr) : OrderedJson(r.reason)}};
  return doc;
}

}  // namespace cohex::explain
