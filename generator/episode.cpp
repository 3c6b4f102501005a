#include "generator/episode.h"

#include <algorithm>
#include <set>

#include "core/error.h"
#include "generator/task_library.h"

namespace cohex::generator {

using rules::action_objects;
using rules::ActionKind;
using rules::apply_dynamics;
using rules::apply_effects;
using rules::check_preconditions;
using rules::display_name;
using rules::execute;
using rules::Holds;
using rules::is_put;
using rules::kFloorId;
using rules::kGripperId;
using rules::Pred;
using rules::relation_name;
using rules::resolve_action;
using rules::state_phrase;
using rules::state_words;
using rules::step_seconds;
using rules::StepOutcome;

Json Fault::to_json() const {
  Json edits_json = Json::array();
  for (const auto& e : edits) {
    edits_json.push_back(
        {{"object", e.object}, {"relation", relation_name(e.relation)}, {"target", e.target}});
  }
  return {{"step", step}, {"edits", edits_json}, {"suppress", suppress}, {"drop", drop}};
}

void apply_edit(Scene* scene, const SceneEdit& edit, const std::string& where) {
  const Object* target = scene->find(edit.target);
  if (!target) throw UserError(where + ": edit target \"" + edit.target + "\" is not in the scene");
  Object* o = scene->find(edit.object);
  const bool spatial = edit.relation != Relation::kInside && edit.relation != Relation::kOnTop;
  if (!o) {
    Object fresh;
    fresh.id = edit.object;
    scene->add_object(fresh, where);
    o = scene->find(edit.object);
    target = scene->find(edit.target);
    if (spatial) {
      // A new object rests where the target rests, or on a surface in the target's area.
      if (!target->parent.empty()) {
        o->parent = target->parent;
        o->parent_relation = target->parent_relation;
        o->area = target->area;
      } else {
        std::string area = scene->area_of(target->id);
        std::string surface;
        for (const auto& s : scene->objects()) {
          if (s.id != kFloorId && s.type->holds == Holds::kOnTop && s.type->fixed() &&
              s.type->capacity == 0 && scene->area_of(s.id) == area) {
            surface = s.id;
            break;
          }
        }
        o->parent = surface.empty() ? kFloorId : surface;
        o->parent_relation = Relation::kOnTop;
        o->area = area;
      }
    }
  } else if (scene->held() == o->id) {
    throw UserError(where + ": cannot move \"" + o->id + "\": it is inside robot gripper");
  }
  if (spatial) {
    scene->add_spatial({edit.object, edit.relation, edit.target});
  } else {
    scene->place(edit.object, edit.target, edit.relation);
  }
}

Episode run_episode(const Scene& scene,
                    const std::vector<Action>& plan,
                    const std::vector<Proposition>& goal,
                    const Fault* fault) {
  Episode ep;
  ep.initial = scene;
  ep.plan = plan;
  Scene cur = scene;
  int clock = 5;
  for (size_t i = 0; i < plan.size(); ++i) {
    const bool faulty = fault && fault->step == static_cast<int>(i);
    if (faulty) {
      for (const auto& e : fault->edits) apply_edit(&cur, e, "fault at step " + std::to_string(i));
    }
    EpisodeStep step;
    step.action = plan[i];
    step.resolved = resolve_action(cur, plan[i]);
    step.time_s = clock;
    step.carried = cur.held();
    clock += step_seconds(plan[i].kind);
    if (faulty && fault->suppress) {
      // Failed execution: the preconditions may hold, but the action has no effect.
      StepOutcome pre = check_preconditions(cur, step.resolved);
      step.ok = false;
      step.reason = pre.ok ? "the action failed to execute" : pre.reason;
      apply_dynamics(&cur);
    } else {
      StepOutcome out = execute(&cur, step.resolved);
      step.ok = out.ok;
      step.reason = out.reason;
      if (out.ok && faulty && fault->drop && !step.carried.empty() && cur.held() == step.carried) {
        cur.drop_held();
        step.ok = false;
        step.reason = display_name(step.carried) + " fell out of robot gripper";
      }
    }
    step.after = cur;
    ep.steps.push_back(std::move(step));
    if (!ep.steps.back().ok) {
      ep.failure_step = static_cast<int>(i);
      break;
    }
  }
  ep.unmet = unmet_goal(cur, goal);
  return ep;
}

void continue_after_failure(Episode* ep) {
  if (ep->failure_step < 0 || ep->steps.empty()) return;
  Scene cur = ep->steps.back().after;
  const EpisodeStep& last = ep->steps.back();
  int clock = last.time_s + step_seconds(last.action.kind);
  for (size_t i = ep->steps.size(); i < ep->plan.size(); ++i) {
    EpisodeStep step;
    step.action = ep->plan[i];
    step.resolved = resolve_action(cur, ep->plan[i]);
    step.time_s = clock;
    step.carried = cur.held();
    clock += step_seconds(ep->plan[i].kind);
    StepOutcome out = execute(&cur, step.resolved);
    step.ok = out.ok;
    step.reason = out.reason;
    step.after = cur;
    ep->steps.push_back(std::move(step));
  }
}

namespace {

std::string join_states(const std::vector<std::string>& phrases) {
  std::string s;
  for (size_t i = 0; i < phrases.size(); ++i) {
    if (i > 0) s += i + 1 == phrases.size() ? " and " : ", ";
    s += phrases[i];
  }
  return s;
}

std::vector<Proposition> state_facts(const Object& o) {
  std::vector<Proposition> out;
  for (const auto& w : state_words(*o.type, o.state, false)) {
    Proposition p;
    p.pred = Pred::kState;
    p.objects = {o.id, w};
    out.push_back(p);
  }
  return out;
}

bool is_support(Relation r) { return r == Relation::kInside || r == Relation::kOnTop; }

}  // namespace

std::string state_sentence(const Object& o) {
  std::vector<std::string> phrases;
  for (const auto& w : state_words(*o.type, o.state, false)) phrases.push_back(state_phrase(w));
  return state_sentence(display_name(o.id), phrases);
}

std::string state_sentence(const std::string& name, const std::vector<std::string>& phrases) {
  if (phrases.empty()) return "";
  return name + " (" + join_states(phrases) + ")";
}

std::string edge_sentence(const GraphEdge& e, bool inverse, bool short_form) {
  std::string a = display_name(e.source);
  std::string b = display_name(e.target);
  if (short_form && e.relation != Relation::kInside && e.relation != Relation::kOnTop) {
    std::string s = edge_sentence(e, inverse, false);
    size_t is = s.find(" is ");
    return is == std::string::npos ? s : s.erase(is, 3);
  }
  switch (e.relation) {
    case Relation::kInside:
      return a + " is inside " + b;
    case Relation::kOnTop:
      return inverse ? b + " is below " + a : a + " is on top of " + b;
    case Relation::kLeftOf:
      return inverse ? b + " is on the right of " + a : a + " is on the left of " + b;
    case Relation::kRightOf:
      return inverse ? b + " is on the left of " + a : a + " is on the right of " + b;
    case Relation::kBeside:
      return inverse ? b + " is beside " + a : a + " is beside " + b;
  }
  return "";
}

Proposition edge_fact(const GraphEdge& e) {
  Proposition p;
  if (e.target == kGripperId) {
    p.pred = Pred::kHolding;
    p.objects = {e.source};
    return p;
  }
  switch (e.relation) {
    case Relation::kInside:
      p.pred = Pred::kInside;
      p.objects = {e.source, e.target};
      break;
    case Relation::kOnTop:
      p.pred = Pred::kOnTop;
      p.objects = {e.source, e.target};
      break;
    case Relation::kLeftOf:
      p.pred = Pred::kLeftOf;
      p.objects = {e.source, e.target};
      break;
    case Relation::kRightOf:
      p.pred = Pred::kLeftOf;
      p.objects = {e.target, e.source};
      break;
    case Relation::kBeside:
      p.pred = Pred::kBeside;
      p.objects = {e.source, e.target};
      break;
  }
  return p;
}

GraphFilter filter_graph(const std::vector<GraphEdge>& edges,
                         const std::vector<std::string>& arguments) {
  auto is_arg = [&](const std::string& id) {
    return std::find(arguments.begin(), arguments.end(), id) != arguments.end();
  };
  GraphFilter f;
  f.arguments = arguments;
  for (const auto& e : edges) {
    if (e.target == kGripperId) continue;
    for (const auto& [x, y] : {std::pair(e.source, e.target), std::pair(e.target, e.source)}) {
      if (!is_arg(x) || is_arg(y)) continue;
      auto& list = is_support(e.relation) ? f.support_neighbours : f.spatial_neighbours;
      if (std::find(list.begin(), list.end(), y) == list.end()) list.push_back(y);
    }
  }
  auto& sup = f.support_neighbours;
  auto& spa = f.spatial_neighbours;
  spa.erase(std::remove_if(spa.begin(), spa.end(),
                           [&](const std::string& id) {
                             return std::find(sup.begin(), sup.end(), id) != sup.end();
                           }),
            spa.end());
  return f;
}

bool shows_edge(const GraphEdge& e,
                const std::vector<std::string>& arguments,
                const std::set<std::string>& shown) {
  if (e.target == kGripperId || !shown.count(e.source) || !shown.count(e.target)) return false;
  auto is_arg = [&](const std::string& id) {
    return std::find(arguments.begin(), arguments.end(), id) != arguments.end();
  };
  return is_arg(e.source) || is_arg(e.target);
}

bool gripper_sentence_relevant(const Scene& after,
                               const Action& resolved,
                               const std::string& carried) {
  switch (resolved.kind) {
    case ActionKind::kPickUp:
      return true;
    case ActionKind::kPutOn:
    case ActionKind::kPutIn: {
      const Object* o = after.find(resolved.object);
      return o == nullptr || o->parent != resolved.target;
    }
    case ActionKind::kNavigate:
      return !carried.empty();
    default:
      return false;
  }
}

Scene intended_scene(const EpisodeStep& step) {
  Scene scene = step.after;
  const Action& a = step.resolved;
  if (step.ok || !scene.find(a.object)) return scene;
  if (is_put(a.kind) && !scene.find(a.target)) return scene;
  // A pick-up with something else in hand shows the new object held; the other one stays
  // where the gripper had it, out of the graph (the authors' say only the step's effect).
  apply_effects(&scene, a);
  return scene;
}

std::vector<ObservationItem> observe(const Scene& after,
                                     const Action& resolved,
                                     const std::string& carried,
                                     const ObservationOptions& opt,
                                     Rng* rng) {
  // A carried object that fell on the way may be out of view (opt.dropped_on_floor_share);
  // drawn only when asked for, so that configs without the option observe what they always did.
  const bool dropped =
      resolved.kind == ActionKind::kNavigate && !carried.empty() && after.held() != carried;
  const bool fallen_out_of_view =
      dropped && opt.dropped_on_floor_share < 1 && !rng->chance(opt.dropped_on_floor_share);
  // The action's arguments, the gripper and what it carried into the step.
  std::vector<std::string> args;
  auto add_arg = [&](const std::string& id) {
    if (!id.empty() && after.find(id) && std::find(args.begin(), args.end(), id) == args.end()) {
      args.push_back(id);
    }
  };
  for (const auto& id : action_objects(resolved)) add_arg(id);
  if (!fallen_out_of_view) add_arg(carried);
  add_arg(after.held());
  const std::vector<GraphEdge> edges = after.edges();
  // Neighbours: every vertex with an edge to an argument, capped per kind.
  GraphFilter filter = filter_graph(edges, args);
  std::vector<std::string>& support_nb = filter.support_neighbours;
  std::vector<std::string>& spatial_nb = filter.spatial_neighbours;
  auto cap = [&](std::vector<std::string>* list, int n) {
    if (static_cast<int>(list->size()) <= n) return;
    rng->shuffle(list);
    list->resize(static_cast<size_t>(std::max(0, n)));
  };
  cap(&support_nb, opt.max_support_neighbours);
  cap(&spatial_nb, opt.max_spatial_neighbours);
  std::set<std::string> shown(args.begin(), args.end());
  shown.insert(support_nb.begin(), support_nb.end());
  shown.insert(spatial_nb.begin(), spatial_nb.end());

  // Drawn only when asked for, so that configs without the option observe what they always did.
  auto short_form = [&](const GraphEdge& e) {
    return opt.short_spatial_phrasing > 0 && e.relation != Relation::kInside &&
           e.relation != Relation::kOnTop && rng->chance(opt.short_spatial_phrasing);
  };
  std::vector<ObservationItem> items;
  if (opt.gripper_sentence == "always" || gripper_sentence_relevant(after, resolved, carried)) {
    ObservationItem g;
    Proposition p;
    if (after.held().empty()) {
      g.sentence = "nothing is inside robot gripper";
      p.pred = Pred::kGripperEmpty;
    } else {
      g.sentence = display_name(after.held()) + " is inside robot gripper";
      p.pred = Pred::kHolding;
      p.objects = {after.held()};
    }
    g.facts = {p};
    items.push_back(g);
  }
  std::set<std::string> mentioned;
  for (const auto& o : after.objects()) {
    if (!shown.count(o.id)) continue;
    std::string s = state_sentence(o);
    if (s.empty()) continue;
    items.push_back({s, state_facts(o)});
    mentioned.insert(o.id);
  }
  for (const auto& e : edges) {
    if (!shows_edge(e, args, shown)) continue;
    bool inverse = e.relation != Relation::kInside && rng->chance(opt.inverse_phrasing);
    items.push_back({edge_sentence(e, inverse, short_form(e)), {edge_fact(e)}});
    mentioned.insert(e.source);
    mentioned.insert(e.target);
  }
  for (const auto& id : args) {
    if (!mentioned.count(id) && id != after.held()) items.push_back({display_name(id), {}});
  }
  // Distractors: context about objects outside the filtered sub-graph.
  if (opt.max_distractors > 0) {
    std::vector<ObservationItem> pool;
    for (const auto& o : after.objects()) {
      if (shown.count(o.id) || o.id == kFloorId) continue;
      std::string s = state_sentence(o);
      if (!s.empty()) pool.push_back({s, state_facts(o)});
    }
    for (const auto& e : edges) {
      if (e.target == kGripperId || shown.count(e.source) || shown.count(e.target)) continue;
      bool inverse = e.relation != Relation::kInside && rng->chance(opt.inverse_phrasing);
      pool.push_back({edge_sentence(e, inverse, short_form(e)), {edge_fact(e)}});
    }
    size_t n = std::min(pool.size(), rng->index(static_cast<size_t>(opt.max_distractors) + 1));
    rng->shuffle(&pool);
    for (size_t i = 0; i < n; ++i) items.push_back(pool[i]);
  }
  if (opt.shuffle) rng->shuffle(&items);
  return items;
}

}  // namespace cohex::generator
