#include "rules/rule_checker.h"

#include <algorithm>
#include <cstdio>

#include "core/error.h"
#include "core/file_util.h"
#include "data/dataset.h"
#include "data/pairs.h"
#include "data/stats.h"
#include "rules/free_text_reader.h"
#include "rules/world.h"

namespace cohex::rules {

using data::failure_family;
using data::read_pairs_file;

namespace {

std::string join(const std::vector<Proposition>& ps) {
  std::string s;
  for (const auto& p : ps) s += (s.empty() ? "" : ", ") + p.to_string();
  return s;
}

// A bare type ("StoveBurner") names an object of that type the observation shows
// ("StoveBurner-4"), as Scene::resolve resolved the plan's argument: the only one shown, or
// when context sentences show several, the lowest-numbered, which is resolve's "first object
// of that type" (task files number instances in the order they list them; the robot's area,
// which resolve prefers, is not in the text). Kept as written when none is shown.
std::string ground(const std::string& id, const std::vector<std::string>& shown) {
  if (id.empty() || id == kUnnamedArgument || type_name_of_id(id) != id) return id;
  if (std::find(shown.begin(), shown.end(), id) != shown.end()) return id;
  std::string best;
  int best_n = 0;
  for (const auto& o : shown) {
    if (type_name_of_id(o) != id || o == id) continue;
    const std::string digits = o.substr(id.size() + 1);
    int n = digits.size() > 6 ? 1000000 : std::stoi(digits);
    if (best.empty() || n < best_n) {
      best = o;
      best_n = n;
    }
  }
  return best.empty() ? id : best;
}

Action ground(Action a, const std::vector<std::string>& shown) {
  a.object = ground(a.object, shown);
  a.target = ground(a.target, shown);
  return a;
}

// The authors' "did not put_in pot" leaves the target out; the attempted action of the same
// kind and object supplies it.
Action fill_unnamed(Action a, const std::optional<Action>& attempt) {
  if (a.target == kUnnamedArgument && attempt && attempt->kind == a.kind &&
      attempt->object == a.object) {
    a.target = attempt->target;
  }
  return a;
}

RuleCheck unread(const std::string& kind, const std::string& reason) {
  RuleCheck r;
  r.unread_kind = kind;
  r.reason = reason;
  return r;
}

RuleCheck judged(const Verdict& v,
                 std::vector<Proposition> premise,
                 std::vector<Proposition> claims) {
  RuleCheck r;
  r.label = v.label;
  r.reason =
      v.why.empty() ? "no premise proposition entails or contradicts " + join(claims) : v.why;
  r.premise = std::move(premise);
  r.claims = std::move(claims);
  return r;
}

// Free-text claims against a premise's steps (the attempted action, or the plan), with the
// last of them the failing step:
// - the placeholder of a missing step's claim becomes the failing step; a step "missing"
//   before a navigation is no claim (a robot moves anywhere unprepared: "never opened the
//   microwave" said of the move to it is about a later step), nor one that is the failing step
//   itself ("did not turn on the faucet" of the turn-on that failed says it failed);
// - a put whose object and target a premise step shares takes that step's kind: free text
//   says "put the mug inside the sink" of the step "put mug on sink";
// - free text describes the moment of the failure, so when it names a failed action other
//   than the observed one, its scene facts are about another moment than this observation's
//   and assert nothing of it (RoboFail observes several steps of one episode against one
//   explanation).
std::vector<Proposition> bind_free_text(std::vector<Proposition> claims,
                                        const std::vector<Action>& steps,
                                        bool observation) {
  std::optional<Action> failing;
  if (!steps.empty()) failing = steps.back();
  auto same_put = [&](Action& a) {
    if (!is_put(a.kind)) return;
    for (const auto& s : steps) {
      if (is_put(s.kind) && s.object == a.object && s.target == a.target) {
        a.kind = s.kind;
      }
    }
  };
  for (auto& c : claims) {
    for (auto& a : c.actions) same_put(a);
  }
  bool other_moment = false;
  for (const auto& c : claims) {
    if (observation && c.pred == Pred::kFailed && failing && c.actions[0] != *failing) {
      other_moment = true;
    }
  }
  std::vector<Proposition> out;
  for (auto c : claims) {
    if (c.pred == Pred::kMissingBefore && is_failing_step(c.actions[1])) {
      if (!failing || failing->kind == ActionKind::kNavigate || c.actions[0] == *failing) continue;
      c.actions[1] = *failing;
    }
    const bool scene = c.pred == Pred::kHolding || c.pred == Pred::kState ||
                       c.pred == Pred::kInside || c.pred == Pred::kOnTop;
    if (scene && other_moment) continue;
    out.push_back(std::move(c));
  }
  return out;
}

RuleCheck check_observation(const std::string& premise_text,
                            const std::vector<Proposition>& read_claims,
                            bool free_text,
                            const RuleCheckOptions& options) {
  auto premise = read_observation_premise(premise_text, options.reader);
  if (!premise) return unread("premise not read", premise.reason);
  const ObservationPremise& obs = *premise.value;
  const std::vector<std::string> none;
  const auto& shown = options.ground_bare_types ? obs.objects : none;
  StepContext ctx;
  ctx.action = ground(obs.attempt, shown);
  std::vector<Proposition> claims;
  for (Proposition c : read_claims) {
    for (auto& o : c.objects) o = ground(o, shown);
    for (auto& a : c.actions) a = fill_unnamed(ground(a, shown), ctx.action);
    claims.push_back(std::move(c));
  }
  if (free_text) claims = bind_free_text(std::move(claims), {*ctx.action}, true);
  std::vector<Proposition> facts = obs.facts;
  Proposition attempt;
  attempt.pred = Pred::kAttempt;
  attempt.actions = {*ctx.action};
  facts.push_back(attempt);
  // What the robot carried into the step: a navigation does not change the gripper, so what it
  // holds after the step is what it carried. When the observation shows an empty gripper (or
  // none), an explanation that it dropped X presupposes that it carried X.
  for (const auto& f : obs.facts) {
    if (f.pred == Pred::kHolding) ctx.carried = f.objects[0];
  }
  if (ctx.carried.empty() && options.presuppose_carried) {
    for (const auto& c : claims) {
      if (c.pred == Pred::kDropped) ctx.carried = c.objects[0];
    }
  }
  return judged(label_observation_pair(facts, claims, ctx), facts, claims);
}

RuleCheck check_plan(const std::string& premise_text,
                     std::vector<Proposition> claims,
                     bool free_text,
                     const RuleCheckOptions& options) {
  auto premise = read_plan_premise(premise_text, options.reader);
  if (!premise) return unread("premise not read", premise.reason);
  const auto& steps = premise.value->steps;
  std::vector<Proposition> facts = plan_facts(steps);
  // The plan runs until the failure (pairs.h: plan_premise), so its last step is the one
  // that failed.
  if (free_text) claims = bind_free_text(std::move(claims), steps, false);
  return judged(label_plan_pair(facts, claims), facts, claims);
}

}  // namespace

RuleCheck check_pair(const PairRecord& pair, const RuleCheckOptions& options) {
  if (pair.premise_type != "observation" && pair.premise_type != "plan") {
    return unread("premise not read",
                  "premise_type \"" + pair.premise_type + "\" is neither observation nor plan");
  }
  auto explanation = read_explanation(pair.hypothesis);
  bool free_text = false;
  if (!explanation && options.free_text) {
    auto free = read_free_text_explanation(pair.hypothesis);
    if (free) {
      explanation = std::move(free);
      free_text = true;
    } else {
      explanation.reason += "; " + free.reason;
    }
  }
  if (!explanation) return unread("hypothesis not read", explanation.reason);
  const auto& claims = explanation.value->claims;
  RuleCheck check = pair.premise_type == "observation"
                        ? check_observation(pair.premise, claims, free_text, options)
                        : check_plan(pair.premise, claims, free_text, options);
  check.form = explanation.value->form;
  return check;
}

std::string pair_family(const std::string& task_id) {
  if (task_id.find("autogen_") != std::string::npos) return failure_family(task_id).value_or("");
  const std::string exp = "_exp";
  if (task_id.size() >= exp.size() &&
      task_id.compare(task_id.size() - exp.size(), exp.size(), exp) == 0) {
    return "robofail";
  }
  return "other";
}

RuleCheckRun check_pairs(const std::vector<PairRecord>& pairs, const RuleCheckOptions& options) {
  RuleCheckRun run;
  for (const auto& p : pairs) {
    RuleCheck r = check_pair(p, options);
    RuleTally& fam = run.summary.families[pair_family(p.task_id)];
    for (RuleTally* t : {&run.summary.total, &fam}) {
      ++t->pairs;
      if (r.label) ++t->read;
      if (r.label && to_string(*r.label) == p.label) ++t->agree;
    }
    if (!r.label) ++run.summary.unread_kinds[r.unread_kind];
    if (!r.form.empty()) {
      RuleTally& form = run.summary.forms[r.form];
      ++form.pairs;
      if (r.label) ++form.read;
      if (r.label && to_string(*r.label) == p.label) ++form.agree;
    }
    run.results.push_back(std::move(r));
  }
  return run;
}

std::string format_rule_predictions(const std::vector<PairRecord>& pairs,
                                    const std::vector<RuleCheck>& results) {
  std::string out;
  for (size_t i = 0; i < pairs.size() && i < results.size(); ++i) {
    const RuleCheck& r = results[i];
    OrderedJson line;
    line["task_id"] = pairs[i].task_id;
    line["premise_type"] = pairs[i].premise_type;
    line["label"] = to_string(r.label.value_or(Coherence::kN));
    line["rule_read"] = r.label.has_value();
    line["rule_reason"] = r.reason;
    out += line.dump() + "\n";
  }
  return out;
}

Json rule_report_json(const std::string& data,
                      const std::vector<PairRecord>& pairs,
                      const RuleCheckRun& run) {
  auto tally = [](const RuleTally& t) {
    return Json{{"pairs", t.pairs},           {"read", t.read},
                {"agree", t.agree},           {"read_pct", t.read_pct()},
                {"agree_pct", t.agree_pct()}, {"agree_of_read_pct", t.agree_of_read_pct()}};
  };
  Json families = Json::object();
  for (const auto& [name, t] : run.summary.families) families[name] = tally(t);
  Json forms = Json::object();
  for (const auto& [form, t] : run.summary.forms) forms[form] = tally(t);
  Json unread_rows = Json::array();
  Json disagreeing = Json::array();
  for (size_t i = 0; i < pairs.size() && i < run.results.size(); ++i) {
    const RuleCheck& r = run.results[i];
    const PairRecord& p = pairs[i];
    Json row = {{"task_id", p.task_id},
                {"premise_type", p.premise_type},
                {"gold", p.label},
                {"hypothesis", p.hypothesis},
                {"reason", r.reason}};
    if (!r.label) {
      row["kind"] = r.unread_kind;
      unread_rows.push_back(row);
    } else if (to_string(*r.label) != p.label) {
      row["rule"] = to_string(*r.label);
      row["premise"] = p.premise;
      disagreeing.push_back(row);
    }
  }
  return {{"data", data},
          {"total", tally(run.summary.total)},
          {"families", families},
          {"unread_kinds", run.summary.unread_kinds},
          {"forms", forms},
          {"unread", unread_rows},
          {"disagreements", disagreeing}};
}

RuleCheckRun run_rules(const RulesOptions& options) {
  if (options.data.empty()) throw UserError("rules: --data is required");
  if (options.out.empty()) throw UserError("rules: --out is required");
  std::vector<PairRecord> pairs = read_pairs_file(options.data, "--data");
  RuleCheckRun run = check_pairs(pairs, options.check);
  write_file_atomic(options.out, format_rule_predictions(pairs, run.results));
  if (!options.report.empty()) {
    write_file_atomic(options.report, rule_report_json(options.data, pairs, run).dump(1) + "\n");
  }
  return run;
}

std::string format_rule_summary(const RuleCheckSummary& s, const std::string& data) {
  auto row = [](const std::string& name, const RuleTally& t) {
    char buf[160];
    std::snprintf(buf, sizeof buf, "  %-18s %6d %7.1f %8.1f %10.1f\n", name.c_str(), t.pairs,
                  t.read_pct(), t.agree_pct(), t.agree_of_read_pct());
    return std::string(buf);
  };
  std::string out = "rules: " + data + ": " + std::to_string(s.total.pairs) + " pairs, " +
                    std::to_string(s.total.read) + " read, " + std::to_string(s.total.agree) +
                    " agree with the file's labels\n";
  out += "  family              pairs  read %  agree %  agree % of read\n";
  for (const auto& [name, t] : s.families) out += row(name, t);
  out += row("all", s.total);
  for (const auto& [kind, n] : s.unread_kinds) {
    out += "rules: " + std::to_string(n) + " pair(s) unread: " + kind + "\n";
  }
  return out;
}

}  // namespace cohex::rules
