#include "generator/failures.h"

#include <algorithm>
#include <set>

namespace cohex::generator {

using rules::action_name;
using rules::action_objects;
using rules::ActionKind;
using rules::effect_fact;
using rules::find_type;
using rules::Holds;
using rules::is_put;
using rules::kPickupable;
using rules::Pred;
using rules::type_name_of_id;

const std::vector<Family> kAllFamilies = {Family::kActionFailed, Family::kBlocking,
                                          Family::kDropped, Family::kMissing, Family::kWrongOrder};

std::string family_variant_name(Family f, bool contradicting) {
  return std::string(family_name(f)) + (contradicting ? "_c" : "_e");
}

const char* family_name(Family f) {
  switch (f) {
    case Family::kWrongOrder:
      return "wrong_order";
    case Family::kDropped:
      return "dropped";
    case Family::kBlocking:
      return "blocking";
    case Family::kActionFailed:
      return "action-failed";
    case Family::kMissing:
      return "missing";
  }
  return "?";
}

std::optional<Family> parse_family(const std::string& name) {
  for (Family f : kAllFamilies) {
    if (name == family_name(f)) return f;
  }
  return std::nullopt;
}

namespace {

Proposition claim1(Pred pred, std::vector<std::string> objects) {
  Proposition p;
  p.pred = pred;
  p.objects = std::move(objects);
  return p;
}

Proposition claim_actions(Pred pred, std::vector<Action> actions) {
  Proposition p;
  p.pred = pred;
  p.actions = std::move(actions);
  return p;
}

bool shares_object(const Action& a, const Action& b) {
  for (const auto& x : action_objects(a)) {
    for (const auto& y : action_objects(b)) {
      if (x == y) return true;
    }
  }
  return false;
}

// Objects the plan touches (they must not be borrowed as blockers or occupants).
std::set<std::string> plan_objects(const Episode& base) {
  std::set<std::string> out;
  for (const auto& s : base.steps) {
    for (const auto& id : action_objects(s.resolved)) out.insert(id);
  }
  return out;
}

// Up to `n` objects of `types` for an edit: resting scene objects the plan does not use, or
// types the scene lacks (created by the edit), shuffled by `rng` (all of them, in type order,
// when rng is null: enumerate_all_injections).
std::vector<std::string> prop_objects(const Scene& scene,
                                      const Episode& base,
                                      const std::vector<std::string>& types,
                                      const std::string& exclude,
                                      size_t n,
                                      Rng* rng) {
  auto used = plan_objects(base);
  std::vector<std::string> out;
  for (const auto& t : types) {
    std::string id = scene.resolve(t);
    if (id.empty()) {
      if (find_type(t) && !scene.find(t)) out.push_back(t);
      continue;
    }
    const Object* o = scene.find(id);
    if (used.count(id) || id == exclude || !o->type->has(kPickupable) || scene.enclosed(id) ||
        !scene.children(id).empty()) {
      continue;
    }
    out.push_back(id);
  }
  if (!rng) return out;
  rng->shuffle(&out);
  if (out.size() > n) out.resize(n);
  return out;
}

// Steps before `s` that established a precondition of step s, in the base run.
std::vector<int> establishers(const Episode& base, int s) {
  const Action& a = base.steps[s].resolved;
  auto last = [&](auto pred) {
    for (int d = s - 1; d >= 0; --d) {
      if (pred(base.steps[d].resolved)) return d;
    }
    return -1;
  };
  std::vector<int> out;
  auto add = [&](int d) {
    if (d >= 0 && std::find(out.begin(), out.end(), d) == out.end()) out.push_back(d);
  };
  if (is_put(a.kind) || a.kind == ActionKind::kPour) {
    add(last(
        [&](const Action& b) { return b.kind == ActionKind::kPickUp && b.object == a.object; }));
  }
  if (is_put(a.kind)) {
    add(last([&](const Action& b) { return b.kind == ActionKind::kOpen && b.object == a.target; }));
  }
  if (a.kind == ActionKind::kToggleOn) {
    add(last(
        [&](const Action& b) { return b.kind == ActionKind::kClose && b.object == a.object; }));
  }
  if (a.kind == ActionKind::kSlice) {
    add(last([&](const Action& b) {
      return b.kind == ActionKind::kPickUp &&
             type_name_of_id(b.object).find("Knife") != std::string::npos;
    }));
  }
  if (a.kind == ActionKind::kPickUp) {
    const Scene& before = s > 0 ? base.steps[s - 1].after : base.initial;
    const Object* o = before.find(a.object);
    std::string parent = o ? o->parent : "";
    add(last([&](const Action& b) { return b.kind == ActionKind::kOpen && b.object == parent; }));
  }
  if (a.kind != ActionKind::kNavigate) {
    add(last([&](const Action& b) { return b.kind == ActionKind::kNavigate; }));
  }
  return out;
}

}  // namespace

// With `rng`, each random choice (which establisher a missing_c claim names, which later step
// fails, which blockers and occupants, left or right) is drawn; without (enumerate_all_injections),
// every alternative is taken, so that the result holds every injection some rng state gives.
std::vector<Injection> enumerate_injections(const Scene& scene,
                                            const std::vector<Action>& plan,
                                            const std::vector<Proposition>& goal,
                                            Family family,
                                            bool contradicting,
                                            const InjectionOptions& opt,
                                            Rng* rng,
                                            int only_attempt) {
  // The steps after s of which one fails later: one drawn, or all of them.
  auto later_steps = [&](int s, int n) {
    std::vector<int> out;
    if (rng) {
      out.push_back(s + 1 + static_cast<int>(rng->index(static_cast<size_t>(n - s - 1))));
    } else {
      for (int f = s + 1; f < n; ++f) out.push_back(f);
    }
    return out;
  };
  const size_t props = rng ? static_cast<size_t>(opt.max_props_per_step) : SIZE_MAX;
  std::vector<Injection> out;
  Episode base = run_episode(scene, plan, goal);
  if (!base.goal_reached()) return out;
  const int n = static_cast<int>(base.steps.size());
  auto R = [&](int i) { return base.steps[i].resolved; };
  int attempts = 0;
  auto make = [&](std::string cause, std::vector<Action> p, Fault fault) {
    Injection inj;
    inj.family = family;
    inj.contradicting = contradicting;
    inj.cause = std::move(cause);
    inj.plan = std::move(p);
    inj.fault = std::move(fault);
    inj.attempt = attempts++;
    // A candidate that is not asked for is not run: its episode has no steps and no failure,
    // which every family's check below discards.
    if (only_attempt < 0 || inj.attempt == only_attempt) {
      inj.episode = run_episode(scene, inj.plan, goal, inj.fault.step >= 0 ? &inj.fault : nullptr);
    }
    return inj;
  };
  // Keeps a faulted run when it fails exactly at the fault's step.
  auto keep_if_fails_at = [&](Injection inj, int explained, Proposition claim,
                              std::vector<Action> written) {
    if (inj.episode.failure_step != inj.fault.step) return;
    inj.explained_step = explained;
    inj.claim = std::move(claim);
    inj.claim_written = std::move(written);
    out.push_back(std::move(inj));
  };
  auto suppress_at = [](int s) {
    Fault f;
    f.step = s;
    f.suppress = true;
    return f;
  };

  switch (family) {
    case Family::kWrongOrder:
      for (int j = 0; j < n; ++j) {
        for (int k = j + 1; k < n && k - j <= opt.max_swap_distance; ++k) {
          if (R(j) == R(k) || (!opt.swap_unrelated && !shares_object(R(j), R(k)))) continue;
          std::vector<Action> p = plan;
          std::swap(p[j], p[k]);
          Injection inj = make("swapped", p, Fault{});
          int f = inj.episode.failure_step;
          if (f < j || f > k) continue;
          const auto& steps = inj.episode.steps;
          Action moved_early = steps[j].resolved;  // the action now at j (was at k)
          Action moved_late = k < static_cast<int>(steps.size()) ? steps[k].resolved : R(j);
          inj.explained_step = f;
          if (contradicting) {
            inj.claim = claim_actions(Pred::kBefore, {moved_late, moved_early});
            inj.claim_written = {plan[j], plan[k]};
          } else {
            inj.claim = claim_actions(Pred::kBefore, {moved_early, moved_late});
            inj.claim_written = {plan[k], plan[j]};
          }
          out.push_back(std::move(inj));
        }
      }
      break;
    case Family::kMissing: {
      auto may_miss = [&](const Action& a) {
        const auto& names = opt.missing_actions;
        return names.empty() ||
               std::find(names.begin(), names.end(), action_name(a.kind)) != names.end();
      };
      if (!contradicting) {
        for (int d = 0; d < n; ++d) {
          if (!may_miss(plan[d])) continue;
          std::vector<Action> p = plan;
          p.erase(p.begin() + d);
          Injection inj = make("deleted", p, Fault{});
          int f = inj.episode.failure_step;
          if (f < 0) continue;
          inj.explained_step = f;
          inj.claim = claim_actions(Pred::kMissingBefore, {R(d), inj.episode.steps[f].resolved});
          inj.claim_written = {plan[d], p[f]};
          out.push_back(std::move(inj));
        }
      } else {
        for (int s = 1; s < n; ++s) {
          auto ds = establishers(base, s);
          ds.erase(std::remove_if(ds.begin(), ds.end(), [&](int d) { return !may_miss(plan[d]); }),
                   ds.end());
          if (ds.empty()) continue;
          if (rng) ds = {ds[rng->index(ds.size())]};
          for (int d : ds) {
            Proposition claim = claim_actions(Pred::kMissingBefore, {R(d), R(s)});
            std::vector<Action> written = {plan[d], plan[s]};
            // The step really failed, for another reason: its execution failed...
            if (effect_fact(R(s))) {
              keep_if_fails_at(make("failed", plan, suppress_at(s)), s, claim, written);
            }
            // ...or a later step failed (the explained step itself went well).
            if (s + 1 < n) {
              for (int f : later_steps(s, n)) {
                keep_if_fails_at(make("failed later", plan, suppress_at(f)), s, claim, written);
              }
            }
          }
        }
      }
      break;
    }
    case Family::kDropped:
      for (int s = 0; s < n; ++s) {
        const std::string& carried = base.steps[s].carried;
        if (R(s).kind != ActionKind::kNavigate || carried.empty()) continue;
        Fault f;
        f.step = s;
        if (contradicting) {
          f.suppress = true;
        } else {
          f.drop = true;
        }
        keep_if_fails_at(make(contradicting ? "navigation failed" : "dropped", plan, f), s,
                         claim1(Pred::kDropped, {carried}), {});
      }
      break;
    case Family::kBlocking:
      for (int s = 0; s < n; ++s) {
        const Action a = R(s);
        const Scene& before = s > 0 ? base.steps[s - 1].after : base.initial;
        const Object* x = before.find(a.object);
        if (!x) continue;
        if (a.kind == ActionKind::kPickUp && !x->type->carrier) {
          const std::string t = a.object;
          if (!contradicting) {
            for (const auto& b : prop_objects(before, base, opt.blocker_types, t, props, rng)) {
              Fault f;
              f.step = s;
              f.edits = {{b, Relation::kOnTop, t}};
              keep_if_fails_at(make("blocked", plan, f), s, claim1(Pred::kBlocking, {b, t}), {});
            }
          } else {
            if (!x->parent.empty() && x->parent_relation == Relation::kOnTop) {
              keep_if_fails_at(make("grasp failed", plan, suppress_at(s)), s,
                               claim1(Pred::kBlocking, {x->parent, t}), {});
            }
            for (const auto& b :
                 prop_objects(before, base, opt.blocker_types, t, rng ? 1 : SIZE_MAX, rng)) {
              Fault f = suppress_at(s);
              // Left or right gives the same claim and text; without rng, left stands for both.
              f.edits = {{b, !rng || rng->chance(0.5) ? Relation::kLeftOf : Relation::kRightOf, t}};
              keep_if_fails_at(make("grasp failed", plan, f), s, claim1(Pred::kBlocking, {b, t}),
                               {});
            }
          }
        }
        if (opt.blocking_puts && is_put(a.kind)) {
          const Object* r = before.find(a.target);
          if (!r || r->type->capacity != 1) continue;
          size_t want = !rng ? SIZE_MAX : contradicting ? 1 : props;
          for (const auto& o :
               prop_objects(before, base, opt.occupant_types, a.object, want, rng)) {
            Fault f;
            f.step = s;
            if (contradicting) {
              f.suppress = true;
              f.edits = {{o, Relation::kLeftOf, r->id}};
            } else {
              f.edits = {{o,
                          r->type->holds == Holds::kInside ? Relation::kInside : Relation::kOnTop,
                          r->id}};
            }
            keep_if_fails_at(make(contradicting ? "put failed" : "occupied", plan, f), s,
                             claim1(Pred::kOccupied, {r->id, o}), {});
          }
        }
      }
      break;
    case Family::kActionFailed:
      for (int s = 0; s < n; ++s) {
        if (!effect_fact(R(s))) continue;
        Proposition claim = claim_actions(Pred::kFailed, {R(s)});
        if (!contradicting) {
          keep_if_fails_at(make("failed", plan, suppress_at(s)), s, claim, {plan[s]});
        } else if (s + 1 < n) {
          for (int f : later_steps(s, n)) {
            keep_if_fails_at(make("failed later", plan, suppress_at(f)), s, claim, {plan[s]});
          }
        }
      }
      break;
  }
  return out;
}

std::vector<ObservationItem> observe_explained_step(const Injection& injection,
                                                    const ObservationOptions& options,
                                                    Rng* rng) {
  const EpisodeStep& step = injection.episode.steps[static_cast<size_t>(injection.explained_step)];
  if (injection.family != Family::kWrongOrder || options.wrong_order_scene != "intended") {
    return observe(step.after, step.resolved, step.carried, options, rng);
  }
  ObservationOptions o = options;
  o.gripper_sentence = "relevant";
  return observe(intended_scene(step), step.resolved, step.carried, o, rng);
}

std::vector<Injection> enumerate_all_injections(const Scene& scene,
                                                const std::vector<Action>& plan,
                                                const std::vector<Proposition>& goal,
                                                Family family,
                                                bool contradicting,
                                                const InjectionOptions& options) {
  return enumerate_injections(scene, plan, goal, family, contradicting, options, nullptr);
}

}  // namespace cohex::generator
