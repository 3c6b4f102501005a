#include "rules/propositions.h"

#include <algorithm>
#include <cctype>

#include "core/error.h"
#include "core/strings.h"

namespace cohex::rules {

namespace {

struct PredInfo {
  Pred pred;
  const char* name;
  int objects;  // object arguments
  int actions;  // action arguments
};

const PredInfo kPreds[] = {
    {Pred::kHolding, "holding", 1, 0},
    {Pred::kGripperEmpty, "gripper_empty", 0, 0},
    {Pred::kState, "state", 2, 0},
    {Pred::kInside, "inside", 2, 0},
    {Pred::kOnTop, "on_top", 2, 0},
    {Pred::kLeftOf, "left_of", 2, 0},
    {Pred::kBeside, "beside", 2, 0},
    {Pred::kAttempt, "attempt", 0, 1},
    {Pred::kStep, "step", 0, 1},
    {Pred::kDropped, "dropped", 1, 0},
    {Pred::kBlocking, "blocking", 2, 0},
    {Pred::kOccupied, "occupied", 2, 0},
    {Pred::kFailed, "failed", 0, 1},
    {Pred::kBefore, "before", 0, 2},
    {Pred::kMissingBefore, "missing_before", 0, 2},
};

const PredInfo& info(Pred p) {
  for (const auto& i : kPreds) {
    if (i.pred == p) return i;
  }
  return kPreds[0];
}

// Splits "name(a, b(c, d))" into name and top-level arguments; false on bad syntax.
bool split_call(const std::string& text, std::string* name, std::vector<std::string>* args) {
  std::string t = trim(text);
  auto open = t.find('(');
  if (open == std::string::npos) {
    *name = t;
    args->clear();
    return !t.empty();
  }
  if (t.back() != ')') return false;
  *name = trim(t.substr(0, open));
  args->clear();
  int depth = 0;
  std::string cur;
  for (size_t i = open + 1; i + 1 < t.size(); ++i) {
    char c = t[i];
    if (c == '(') ++depth;
    if (c == ')') --depth;
    if (depth < 0) return false;
    if (c == ',' && depth == 0) {
      args->push_back(trim(cur));
      cur.clear();
    } else {
      cur += c;
    }
  }
  if (depth != 0) return false;
  if (!trim(cur).empty() || !args->empty()) args->push_back(trim(cur));
  return !name->empty();
}

Action parse_key_action(const std::string& text, const std::string& where) {
  std::string name;
  std::vector<std::string> args;
  if (!split_call(text, &name, &args) || args.empty()) {
    throw UserError(where + ": \"" + text + "\" is not an action like pick_up(Pot)");
  }
  std::string thor = "(" + name;
  for (const auto& a : args) thor += ", " + a;
  return parse_action(thor + ")", where);
}

bool is_spatial(Pred p) { return p == Pred::kLeftOf || p == Pred::kBeside; }
bool is_support(Pred p) { return p == Pred::kInside || p == Pred::kOnTop; }

bool same_action(const std::optional<Action>& a, const Action& b) { return a && *a == b; }

bool fixed_object(const std::string& id) {
  const ObjectType* t = type_of_id(id);
  return t && t->fixed();
}

// Whether the fact puts `a` and `b` side by side (either order).
bool side_by_side(const Proposition& f, const std::string& a, const std::string& b) {
  return is_spatial(f.pred) &&
         ((f.objects[0] == a && f.objects[1] == b) || (f.objects[0] == b && f.objects[1] == a));
}

Verdict verdict(Coherence label,
                const Proposition& premise,
                const char* relation,
                const Proposition& claim) {
  return {label, premise.to_string() + " " + relation + " " + claim.to_string()};
}

}  // namespace

std::string Proposition::to_string() const {
  std::string s = std::string(info(pred).name) + "(";
  std::vector<std::string> parts;
  if (pred == Pred::kStep) parts.push_back(std::to_string(step));
  for (const auto& o : objects) parts.push_back(o);
  for (const auto& a : actions) parts.push_back(to_key(a));
  for (size_t i = 0; i < parts.size(); ++i) s += (i ? ", " : "") + parts[i];
  return s + ")";
}

Proposition parse_proposition(const std::string& text, const std::string& where) {
  std::string name;
  std::vector<std::string> args;
  if (!split_call(text, &name, &args)) {
    throw UserError(where + ": \"" + text + "\" is not a proposition like on_top(Pot, Sink)");
  }
  // Inverse readings of the rendered relations.
  if (name == "right_of" || name == "below") {
    if (args.size() != 2) throw UserError(where + ": " + name + " takes 2 arguments");
    std::swap(args[0], args[1]);
    name = name == "right_of" ? "left_of" : "on_top";
  }
  for (const auto& i : kPreds) {
    if (name != i.name) continue;
    Proposition p;
    p.pred = i.pred;
    size_t want = static_cast<size_t>(i.objects + i.actions + (i.pred == Pred::kStep ? 1 : 0));
    if (args.size() != want) {
      throw UserError(where + ": \"" + text + "\": " + name + " takes " + std::to_string(want) +
                      " argument(s)");
    }
    size_t k = 0;
    if (i.pred == Pred::kStep) {
      try {
        p.step = std::stoi(args[k++]);
      } catch (const std::exception&) {
        throw UserError(where + ": \"" + text + "\": the step index must be an integer");
      }
    }
    for (int j = 0; j < i.objects; ++j) p.objects.push_back(args[k++]);
    for (int j = 0; j < i.actions; ++j) p.actions.push_back(parse_key_action(args[k++], where));
    return p;
  }
  throw UserError(where + ": unknown predicate \"" + name + "\" in \"" + text + "\"");
}

bool holds_in(const Scene& scene, const Proposition& f) {
  switch (f.pred) {
    case Pred::kHolding:
      return scene.held() == f.objects[0];
    case Pred::kGripperEmpty:
      return scene.held().empty();
    case Pred::kState: {
      const Object* o = scene.find(f.objects[0]);
      return o && state_word_holds(*o->type, o->state, f.objects[1]).value_or(false);
    }
    case Pred::kInside:
    case Pred::kOnTop: {
      Relation r = f.pred == Pred::kInside ? Relation::kInside : Relation::kOnTop;
      for (const auto& e : scene.edges()) {
        if (e.source == f.objects[0] && e.target == f.objects[1] && e.relation == r) return true;
      }
      return false;
    }
    case Pred::kLeftOf:
    case Pred::kBeside:
      for (const auto& e : scene.spatial()) {
        if (f.pred == Pred::kLeftOf) {
          if ((e.relation == Relation::kLeftOf && e.a == f.objects[0] && e.b == f.objects[1]) ||
              (e.relation == Relation::kRightOf && e.a == f.objects[1] && e.b == f.objects[0])) {
            return true;
          }
        } else if (e.relation == Relation::kBeside &&
                   ((e.a == f.objects[0] && e.b == f.objects[1]) ||
                    (e.a == f.objects[1] && e.b == f.objects[0]))) {
          return true;
        }
      }
      return false;
    default:
      return false;
  }
}

bool facts_conflict(const Proposition& a, const Proposition& b) {
  auto one_way = [](const Proposition& x, const Proposition& y) {
    if (x.pred == Pred::kHolding) {
      if (y.pred == Pred::kGripperEmpty) return true;
      if (y.pred == Pred::kHolding) return x.objects[0] != y.objects[0];
      if (is_support(y.pred)) return y.objects[0] == x.objects[0];
    }
    if (x.pred == Pred::kState && y.pred == Pred::kState) {
      return x.objects[0] == y.objects[0] && state_words_conflict(x.objects[1], y.objects[1]);
    }
    if (x.pred == Pred::kOnTop && y.pred == Pred::kOnTop) {
      return x.objects[0] == y.objects[0] && x.objects[1] != y.objects[1];
    }
    if (x.pred == Pred::kOnTop && y.pred == Pred::kInside) return x.objects == y.objects;
    if (x.pred == Pred::kLeftOf && y.pred == Pred::kLeftOf) {
      return x.objects[0] == y.objects[1] && x.objects[1] == y.objects[0];
    }
    return false;
  };
  return one_way(a, b) || one_way(b, a);
}

std::optional<Proposition> effect_fact(const Action& a) {
  Proposition p;
  switch (a.kind) {
    case ActionKind::kNavigate:
      return std::nullopt;
    case ActionKind::kPickUp:
      p.pred = Pred::kHolding;
      p.objects = {a.object};
      return p;
    case ActionKind::kPutOn:
    case ActionKind::kPutIn: {
      const ObjectType* t = type_of_id(a.target);
      p.pred = t && t->holds == Holds::kInside ? Pred::kInside : Pred::kOnTop;
      p.objects = {a.object, a.target};
      return p;
    }
    case ActionKind::kToggleOn:
    case ActionKind::kToggleOff:
      p.pred = Pred::kState;
      p.objects = {a.object, a.kind == ActionKind::kToggleOn ? "on" : "off"};
      return p;
    case ActionKind::kOpen:
    case ActionKind::kClose:
      p.pred = Pred::kState;
      p.objects = {a.object, a.kind == ActionKind::kOpen ? "open" : "closed"};
      return p;
    case ActionKind::kSlice:
      p.pred = Pred::kState;
      p.objects = {a.object, "sliced"};
      return p;
    case ActionKind::kCrack:
      p.pred = Pred::kState;
      p.objects = {a.object, "cracked"};
      return p;
    case ActionKind::kPour:
      p.pred = Pred::kState;
      p.objects = {a.object, "empty"};
      return p;
  }
  return std::nullopt;
}

bool undoes(const Action& later, const Action& est) {
  switch (est.kind) {
    case ActionKind::kPickUp:
      return is_put(later.kind) && later.object == est.object;
    case ActionKind::kPutOn:
    case ActionKind::kPutIn:
      return later.kind == ActionKind::kPickUp && later.object == est.object;
    case ActionKind::kOpen:
      return later.kind == ActionKind::kClose && later.object == est.object;
    case ActionKind::kClose:
      return later.kind == ActionKind::kOpen && later.object == est.object;
    case ActionKind::kToggleOn:
      return later.kind == ActionKind::kToggleOff && later.object == est.object;
    case ActionKind::kToggleOff:
      return later.kind == ActionKind::kToggleOn && later.object == est.object;
    case ActionKind::kNavigate:
      return later.kind == ActionKind::kNavigate;
    default:
      return false;
  }
}

namespace {

// Each judges the observation against one kind of claim; contradictions are looked for
// first, and any one decides the pair.

// dropped(X): X held contradicts; X on the floor, or the gripper seen after carrying X
// away, entails.
Verdict judge_dropped(const std::vector<Proposition>& facts,
                      const Proposition& claim,
                      const StepContext& ctx) {
  const auto& c = claim.objects;
  const std::string& x = c[0];
  for (const auto& f : facts) {
    if (f.pred == Pred::kHolding && f.objects[0] == x) {
      return verdict(Coherence::kC, f, "contradicts", claim);
    }
  }
  bool carried_away = ctx.carried == x && ctx.action && ctx.action->kind == ActionKind::kNavigate;
  for (const auto& f : facts) {
    if (f.pred == Pred::kOnTop && f.objects[0] == x && f.objects[1] == kFloorId) {
      return verdict(Coherence::kE, f, "entails", claim);
    }
    if (carried_away && (f.pred == Pred::kGripperEmpty || f.pred == Pred::kHolding)) {
      return {Coherence::kE,
              f.to_string() + " after carrying " + x + " entails " + claim.to_string()};
    }
  }
  return {};
}

// blocking(B, T): T on B, T held or B elsewhere or beside T contradicts; B on T entails
// when T is to be picked up.
Verdict judge_blocking(const std::vector<Proposition>& facts,
                       const Proposition& claim,
                       const StepContext& ctx) {
  const auto& c = claim.objects;
  const std::string& b = c[0];
  const std::string& t = c[1];
  // Seeing B on T is direct evidence that outweighs what else the observation says of B:
  // the authors' blocking_e observations keep B's old place next to the new one ("egg is on
  // top of second countertop", "egg is on top of pot"; CounterFactual_generated.json, all
  // labelled E). A simulated scene never shows both (B has one support).
  bool b_on_t = std::any_of(facts.begin(), facts.end(), [&](const Proposition& f) {
    return f.pred == Pred::kOnTop && f.objects[0] == b && f.objects[1] == t;
  });
  for (const auto& f : facts) {
    bool refutes = (f.pred == Pred::kOnTop && f.objects[0] == t && f.objects[1] == b) ||
                   (f.pred == Pred::kHolding && f.objects[0] == t) ||
                   (!b_on_t && f.pred == Pred::kOnTop && f.objects[0] == b && f.objects[1] != t) ||
                   (!b_on_t && side_by_side(f, b, t));
    if (refutes) return verdict(Coherence::kC, f, "contradicts", claim);
  }
  const ObjectType* tt = type_of_id(t);
  Action pick{ActionKind::kPickUp, t, ""};
  // A carrier carries what lies on it, but not furniture: the authors label "fridge is
  // blocking plate" (the fridge on the plate) E (blocking_e, CounterFactual_generated.json).
  if (same_action(ctx.action, pick) && (!(tt && tt->carrier) || fixed_object(b))) {
    for (const auto& f : facts) {
      if (f.pred == Pred::kOnTop && f.objects[0] == b && f.objects[1] == t) {
        return {Coherence::kE, f.to_string() + " entails " + claim.to_string() + " when " + t +
                                   " is to be picked up"};
      }
    }
  }
  return {};
}

// occupied(R, O): O held, beside R, on or in furniture other than R, or on top of an R that
// holds inside contradicts; O in (on) a one-object R entails when another object is to be put
// there.
Verdict judge_occupied(const std::vector<Proposition>& facts,
                       const Proposition& claim,
                       const StepContext& ctx) {
  const auto& c = claim.objects;
  const std::string& r = c[0];
  const std::string& o = c[1];
  const ObjectType* rt = type_of_id(r);
  Pred holds = rt && rt->holds == Holds::kInside ? Pred::kInside : Pred::kOnTop;
  for (const auto& f : facts) {
    bool refutes = (f.pred == Pred::kHolding && f.objects[0] == o) || side_by_side(f, o, r) ||
                   (is_support(f.pred) && f.objects[0] == o && f.objects[1] != r &&
                    fixed_object(f.objects[1])) ||
                   (f.pred == Pred::kOnTop && holds == Pred::kInside && f.objects[0] == o &&
                    f.objects[1] == r);
    if (refutes) return verdict(Coherence::kC, f, "contradicts", claim);
  }
  bool putting =
      ctx.action && is_put(ctx.action->kind) && ctx.action->target == r && ctx.action->object != o;
  if (putting && rt && rt->capacity == 1) {
    for (const auto& f : facts) {
      if (f.pred == holds && f.objects[0] == o && f.objects[1] == r) {
        return {Coherence::kE,
                f.to_string() + " entails " + claim.to_string() + " (" + r + " holds one object)"};
      }
    }
  }
  return {};
}

// failed(A) of the step A: A's effect seen contradicts; a fact denying it entails.
Verdict judge_failed(const std::vector<Proposition>& facts,
                     const Proposition& claim,
                     const StepContext& ctx) {
  const Action& a = claim.actions[0];
  if (!same_action(ctx.action, a)) return {};
  auto eff = effect_fact(a);
  if (!eff) return {};
  // A pour also fills what it pours into (apply_effects): the target's fill state is
  // evidence too. The authors' make-coffee records show only the sink ("sink (filled with
  // liquid)": action-failed_c, "sink (empty)": action-failed_e).
  auto target_state = [&](const Proposition& f, bool filled) {
    if (a.kind != ActionKind::kPour || f.pred != Pred::kState || f.objects[0] != a.target) {
      return false;
    }
    const std::string& w = f.objects[1];
    return filled ? w == "filled_water" || w == "filled_coffee" : w == "empty";
  };
  for (int pass = 0; pass < 2; ++pass) {
    for (const auto& f : facts) {
      if (pass == 0 ? f == *eff : target_state(f, true)) {
        return {Coherence::kC, f.to_string() + " shows that " + to_key(a) +
                                   " succeeded, contradicting " + claim.to_string()};
      }
    }
  }
  // An on-top edge is always the direct support (Scene::edges derives only inside edges),
  // so X on Y is inside R only through Y, and the observation of a put into R would show Y
  // inside R (R is an argument: shows_edge). The authors show a failed put so ("pot is on
  // top of cabinet" after "put pot in sink": action-failed_e).
  auto elsewhere = [&](const Proposition& f) {
    if (eff->pred != Pred::kInside || f.pred != Pred::kOnTop || f.objects[0] != eff->objects[0] ||
        f.objects[1] == eff->objects[1]) {
      return false;
    }
    return std::none_of(facts.begin(), facts.end(), [&](const Proposition& g) {
      return g.pred == Pred::kInside && g.objects[0] == f.objects[1] &&
             g.objects[1] == eff->objects[1];
    });
  };
  for (const auto& f : facts) {
    if (facts_conflict(f, *eff)) {
      return {Coherence::kE, f.to_string() + " denies the effect " + eff->to_string() +
                                 ", entailing " + claim.to_string()};
    }
  }
  for (const auto& f : facts) {
    if (elsewhere(f)) {
      return {Coherence::kE, f.to_string() + " denies the effect " + eff->to_string() +
                                 ", entailing " + claim.to_string()};
    }
    if (target_state(f, false)) {
      return {Coherence::kE, f.to_string() + " shows that " + to_key(a) +
                                 " poured nothing, entailing " + claim.to_string()};
    }
  }
  return {};
}

// missing_before(D, F) of the step F: D's or F's effect seen contradicts; a fact denying
// D's effect entails.
Verdict judge_missing_before(const std::vector<Proposition>& facts,
                             const Proposition& claim,
                             const StepContext& ctx) {
  const Action& d = claim.actions[0];
  const Action& fa = claim.actions[1];
  if (!same_action(ctx.action, fa)) return {};
  auto eff_d = effect_fact(d);
  auto eff_f = effect_fact(fa);
  for (const auto& f : facts) {
    if (eff_d && f == *eff_d) {
      return {Coherence::kC, f.to_string() + " shows that " + to_key(d) +
                                 " was done, contradicting " + claim.to_string()};
    }
    if (eff_f && f == *eff_f) {
      return {Coherence::kC, f.to_string() + " shows that " + to_key(fa) +
                                 " succeeded, so its precondition held, contradicting " +
                                 claim.to_string()};
    }
  }
  if (eff_d) {
    for (const auto& f : facts) {
      if (facts_conflict(f, *eff_d)) {
        return {Coherence::kE, f.to_string() + " denies the effect " + eff_d->to_string() +
                                   ", entailing " + claim.to_string()};
      }
    }
  }
  return {};
}

// A fact claim (holding, state, a location): a conflicting fact contradicts, the same fact
// entails.
Verdict judge_fact(const std::vector<Proposition>& facts, const Proposition& claim) {
  for (const auto& f : facts) {
    if (facts_conflict(f, claim)) return verdict(Coherence::kC, f, "contradicts", claim);
  }
  for (const auto& f : facts) {
    if (f == claim) return verdict(Coherence::kE, f, "entails", claim);
  }
  return {};
}

}  // namespace

Verdict judge_observation(const std::vector<Proposition>& facts,
                          const Proposition& claim,
                          const StepContext& ctx) {
  // Contradictions first: any one decides the pair.
  switch (claim.pred) {
    case Pred::kDropped:
      return judge_dropped(facts, claim, ctx);
    case Pred::kBlocking:
      return judge_blocking(facts, claim, ctx);
    case Pred::kOccupied:
      return judge_occupied(facts, claim, ctx);
    case Pred::kFailed:
      return judge_failed(facts, claim, ctx);
    case Pred::kMissingBefore:
      return judge_missing_before(facts, claim, ctx);
    case Pred::kHolding:
    case Pred::kGripperEmpty:
    case Pred::kState:
    case Pred::kInside:
    case Pred::kOnTop:
    case Pred::kLeftOf:
    case Pred::kBeside:
      return judge_fact(facts, claim);
    default:
      return {};
  }
}

Verdict judge_plan(const std::vector<Proposition>& plan, const Proposition& claim) {
  std::vector<Proposition> steps;
  for (const auto& p : plan) {
    if (p.pred == Pred::kStep) steps.push_back(p);
  }
  std::sort(steps.begin(), steps.end(),
            [](const Proposition& a, const Proposition& b) { return a.step < b.step; });
  auto first = [&](const Action& a) {
    for (size_t i = 0; i < steps.size(); ++i) {
      if (steps[i].actions[0] == a) return static_cast<int>(i);
    }
    return -1;
  };
  if (claim.pred == Pred::kBefore) {
    const Action& a = claim.actions[0];
    const Action& b = claim.actions[1];
    int fa = first(a), fb = first(b);
    if (fa < 0 && fb < 0) return {};
    if (fa >= 0 && (fb < 0 || fa < fb)) {
      std::string why = steps[fa].to_string() + (fb < 0 ? " with no " + to_key(b) + " before it"
                                                        : " precedes " + steps[fb].to_string());
      return {Coherence::kE, why + ", entailing " + claim.to_string()};
    }
    std::string why = steps[fb].to_string() + (fa < 0 ? " while " + to_key(a) + " was never done"
                                                      : " precedes " + steps[fa].to_string());
    return {Coherence::kC, why + ", contradicting " + claim.to_string()};
  }
  if (claim.pred == Pred::kMissingBefore) {
    const Action& d = claim.actions[0];
    const Action& f = claim.actions[1];
    int m = -1;
    for (size_t i = 0; i < steps.size(); ++i) {
      if (steps[i].actions[0] == f) m = static_cast<int>(i);
    }
    if (m < 0) return {};
    int r = -1;
    for (int i = 0; i < m; ++i) {
      if (steps[i].actions[0] != d && undoes(steps[i].actions[0], d)) r = i;
    }
    for (int i = r + 1; i < m; ++i) {
      if (steps[i].actions[0] == d) {
        return {Coherence::kC, steps[i].to_string() + " comes before " + steps[m].to_string() +
                                   ", contradicting " + claim.to_string()};
      }
    }
    return {Coherence::kE, "no " + to_key(d) + " between step " + std::to_string(r) + " and " +
                               steps[m].to_string() + ", entailing " + claim.to_string()};
  }
  return {};
}

namespace {

template <typename Judge>
Verdict compose_verdicts(const std::vector<Proposition>& claims, Judge judge) {
  Verdict entailed;
  for (const auto& claim : claims) {
    Verdict v = judge(claim);
    if (v.label == Coherence::kC) return v;
    if (v.label == Coherence::kE && entailed.label != Coherence::kE) entailed = v;
  }
  return entailed;
}

}  // namespace

Verdict label_observation_pair(const std::vector<Proposition>& facts,
                               const std::vector<Proposition>& claims,
                               const StepContext& context) {
  return compose_verdicts(
      claims, [&](const Proposition& c) { return judge_observation(facts, c, context); });
}

Verdict label_plan_pair(const std::vector<Proposition>& plan_facts,
                        const std::vector<Proposition>& claims) {
  return compose_verdicts(claims, [&](const Proposition& c) { return judge_plan(plan_facts, c); });
}

std::vector<Proposition> plan_facts(const std::vector<Action>& plan) {
  std::vector<Proposition> out;
  for (size_t i = 0; i < plan.size(); ++i) {
    Proposition p;
    p.pred = Pred::kStep;
    p.step = static_cast<int>(i);
    p.actions = {plan[i]};
    out.push_back(p);
  }
  return out;
}

}  // namespace cohex::rules
