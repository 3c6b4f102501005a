#include "datagen/actions.h"

#include <cctype>
#include <cstdio>

#include "core/error.h"
#include "core/strings.h"

namespace cohex::datagen {

namespace {

struct KindInfo {
  ActionKind kind;
  const char* name;
  int args;
};

const KindInfo kKinds[] = {
    {ActionKind::kNavigate, "navigate_to_obj", 1},
    {ActionKind::kPickUp, "pick_up", 1},
    {ActionKind::kPutOn, "put_on", 2},
    {ActionKind::kPutIn, "put_in", 2},
    {ActionKind::kToggleOn, "toggle_on", 1},
    {ActionKind::kToggleOff, "toggle_off", 1},
    {ActionKind::kOpen, "open_obj", 1},
    {ActionKind::kClose, "close_obj", 1},
    {ActionKind::kSlice, "slice_obj", 1},
    {ActionKind::kCrack, "crack_obj", 1},
    {ActionKind::kPour, "pour", 2},
};

bool is_knife(const Scene& scene, const std::string& id) {
  const Object* o = scene.find(id);
  return o && (o->type->name == "Knife" || o->type->name == "ButterKnife");
}

}  // namespace

const char* action_name(ActionKind kind) {
  for (const auto& k : kKinds) {
    if (k.kind == kind) return k.name;
  }
  return "?";
}

Action parse_action(const std::string& text, const std::string& where) {
  std::string t = trim(text);
  if (t.size() < 2 || t.front() != '(' || t.back() != ')') {
    throw UserError(where + ": action \"" + text + "\" must look like \"(pick_up, Pot)\"");
  }
  std::vector<std::string> parts;
  std::string cur;
  for (char c : t.substr(1, t.size() - 2)) {
    if (c == ',') {
      parts.push_back(trim(cur));
      cur.clear();
    } else {
      cur += c;
    }
  }
  parts.push_back(trim(cur));
  for (const auto& k : kKinds) {
    if (parts[0] != k.name) continue;
    if (static_cast<int>(parts.size()) - 1 != k.args) {
      throw UserError(where + ": action \"" + text + "\": " + k.name + " takes " +
                      std::to_string(k.args) + " argument(s)");
    }
    for (size_t i = 1; i < parts.size(); ++i) {
      if (parts[i].empty())
        throw UserError(where + ": action \"" + text + "\" has an empty argument");
    }
    Action a;
    a.kind = k.kind;
    a.object = parts[1];
    if (k.args == 2) a.target = parts[2];
    return a;
  }
  std::string names;
  for (const auto& k : kKinds) names += std::string(names.empty() ? "" : ", ") + k.name;
  throw UserError(where + ": unknown action \"" + parts[0] + "\" in \"" + text +
                  "\" (expected one of " + names + ")");
}

std::string to_thor(const Action& a) {
  std::string s = std::string("(") + action_name(a.kind) + ", " + a.object;
  if (!a.target.empty()) s += ", " + a.target;
  return s + ")";
}

std::string to_key(const Action& a) {
  std::string s = std::string(action_name(a.kind)) + "(" + a.object;
  if (!a.target.empty()) s += ", " + a.target;
  return s + ")";
}

std::string plan_text(const Action& a, PlanStyle style) {
  const bool rf = style == PlanStyle::kRoboFail;
  std::string x = display_name(a.object);
  std::string y = a.target.empty() ? "" : display_name(a.target);
  std::string s;
  switch (a.kind) {
    case ActionKind::kNavigate:
      s = "move to " + x;
      break;
    case ActionKind::kPickUp:
      s = "pick up " + x;
      break;
    case ActionKind::kPutOn:
      s = "put " + x + " on " + y;
      break;
    case ActionKind::kPutIn:
      s = "put " + x + " in " + y;
      break;
    case ActionKind::kToggleOn:
      s = (rf ? "toggle on " : "turn on ") + x;
      break;
    case ActionKind::kToggleOff:
      s = (rf ? "toggle off " : "turn off ") + x;
      break;
    case ActionKind::kOpen:
      s = "open " + x;
      break;
    case ActionKind::kClose:
      s = "close " + x;
      break;
    case ActionKind::kSlice:
      s = "slice " + x;
      break;
    case ActionKind::kCrack:
      s = "crack " + x;
      break;
    case ActionKind::kPour:
      s = (rf ? "pour liquid from " + x + " into " : "pour " + x + " into ") + y;
      break;
  }
  if (rf && !s.empty()) s[0] = static_cast<char>(std::toupper(static_cast<unsigned char>(s[0])));
  return s;
}

std::string gerund_text(const Action& a) {
  std::string text = plan_text(a);
  auto space = text.find(' ');
  std::string verb = text.substr(0, space);
  std::string rest = space == std::string::npos ? "" : text.substr(space);
  std::string g;
  if (verb == "move") {
    g = "moving";
  } else if (verb == "close" || verb == "slice") {
    g = verb.substr(0, verb.size() - 1) + "ing";
  } else if (verb == "put") {
    g = "putting";
  } else {
    g = verb + "ing";
  }
  return g + rest;
}

std::vector<std::string> action_objects(const Action& a) {
  std::vector<std::string> out{a.object};
  if (!a.target.empty()) out.push_back(a.target);
  return out;
}

Action resolve_action(const Scene& scene, const Action& a) {
  Action r = a;
  std::string o = scene.resolve(a.object);
  if (!o.empty()) r.object = o;
  if (!a.target.empty()) {
    std::string t = scene.resolve(a.target);
    if (!t.empty()) r.target = t;
  }
  return r;
}

StepOutcome check_preconditions(const Scene& scene, const Action& a) {
  auto fail = [](std::string why) { return StepOutcome{false, std::move(why)}; };
  const Object* x = scene.find(a.object);
  if (!x) return fail("there is no " + display_name(a.object) + " in the scene");
  const std::string xn = display_name(x->id);
  auto in_reach = [&](const Object* o) -> std::string {
    if (scene.reachable(o->id)) return "";
    if (scene.enclosed(o->id)) return display_name(o->id) + " is inside a closed receptacle";
    return display_name(o->id) + " is out of reach";
  };
  switch (a.kind) {
    case ActionKind::kNavigate:
      if (x->id == scene.held()) return fail("the robot is holding " + xn);
      return {};
    case ActionKind::kPickUp: {
      if (!x->type->has(kPickupable)) return fail(xn + " cannot be picked up");
      if (!scene.held().empty()) {
        return fail(display_name(scene.held()) + " is already inside robot gripper");
      }
      if (auto why = in_reach(x); !why.empty()) return fail(why);
      if (!x->type->carrier) {
        for (const auto& c : scene.children(x->id)) {
          if (scene.find(c)->parent_relation == Relation::kOnTop) {
            return fail(display_name(c) + " is on top of " + xn);
          }
        }
      }
      return {};
    }
    case ActionKind::kPutOn:
    case ActionKind::kPutIn: {
      if (scene.held() != x->id) return fail(xn + " is not inside robot gripper");
      const Object* r = scene.find(a.target);
      if (!r) return fail("there is no " + display_name(a.target) + " in the scene");
      const std::string rn = display_name(r->id);
      if (!r->type->has(kReceptacle) || r->id == x->id) return fail(rn + " is not a receptacle");
      if (auto why = in_reach(r); !why.empty()) return fail(why);
      if (r->type->has(kOpenable) && !r->state.open) return fail(rn + " is closed");
      if (r->type->capacity > 0) {
        auto inside = scene.children(r->id);
        if (static_cast<int>(inside.size()) >= r->type->capacity) {
          return fail(rn + " is occupied by " + display_name(inside.front()));
        }
      }
      if (r->type->has(kToggleable) && r->state.on &&
          (r->type->name == "CoffeeMachine" || r->type->name == "Toaster")) {
        return fail(rn + " is running");
      }
      return {};
    }
    case ActionKind::kToggleOn:
    case ActionKind::kToggleOff: {
      if (!x->type->has(kToggleable)) return fail(xn + " cannot be turned on or off");
      if (auto why = in_reach(x); !why.empty()) return fail(why);
      bool on = a.kind == ActionKind::kToggleOn;
      if (x->state.on == on) return fail(xn + " is already turned " + (on ? "on" : "off"));
      if (on && x->type->has(kOpenable) && x->type->name == "Microwave" && x->state.open) {
        return fail(xn + " is open");
      }
      return {};
    }
    case ActionKind::kOpen:
    case ActionKind::kClose: {
      if (!x->type->has(kOpenable)) return fail(xn + " cannot be opened or closed");
      if (auto why = in_reach(x); !why.empty()) return fail(why);
      bool open = a.kind == ActionKind::kOpen;
      if (x->state.open == open) return fail(xn + " is already " + (open ? "open" : "closed"));
      // REFLECT heatPotato-1: a microwave that is turned on cannot be opened.
      if (open && x->type->has(kToggleable) && x->state.on) return fail(xn + " is turned on");
      return {};
    }
    case ActionKind::kSlice: {
      if (!x->type->has(kSliceable)) return fail(xn + " cannot be sliced");
      if (x->state.sliced) return fail(xn + " is already sliced");
      if (auto why = in_reach(x); !why.empty()) return fail(why);
      if (!is_knife(scene, scene.held())) return fail("there is no knife inside robot gripper");
      return {};
    }
    case ActionKind::kCrack: {
      if (!x->type->has(kBreakable)) return fail(xn + " cannot be cracked");
      if (x->state.cracked) return fail(xn + " is already cracked");
      if (auto why = in_reach(x); !why.empty()) return fail(why);
      return {};
    }
    case ActionKind::kPour: {
      if (scene.held() != x->id) return fail(xn + " is not inside robot gripper");
      if (!x->type->has(kFillable) || x->state.fill == Fill::kEmpty) return fail(xn + " is empty");
      const Object* y = scene.find(a.target);
      if (!y || y->id == x->id)
        return fail("there is no " + display_name(a.target) + " to pour into");
      if (auto why = in_reach(y); !why.empty()) return fail(why);
      return {};
    }
  }
  return {};
}

void apply_effects(Scene* scene, const Action& a) {
  Object* x = scene->find(a.object);
  if (!x) return;
  switch (a.kind) {
    case ActionKind::kNavigate:
      scene->set_robot(scene->area_of(x->id), x->id);
      break;
    case ActionKind::kPickUp:
      scene->hold(x->id);
      break;
    case ActionKind::kPutOn:
    case ActionKind::kPutIn: {
      const Object* r = scene->find(a.target);
      // ai2thor places by receptacle: a sink or a coffee machine contains, a counter supports,
      // whichever of put_on/put_in the plan says (REFLECT writes both for the sink).
      Relation rel = r->type->holds == Holds::kInside ? Relation::kInside : Relation::kOnTop;
      scene->place(x->id, r->id, rel);
      break;
    }
    case ActionKind::kToggleOn:
      x->state.on = true;
      break;
    case ActionKind::kToggleOff:
      x->state.on = false;
      break;
    case ActionKind::kOpen:
      x->state.open = true;
      break;
    case ActionKind::kClose:
      x->state.open = false;
      break;
    case ActionKind::kSlice: {
      x->state.sliced = true;
      if (!x->type->slice_type.empty() && !scene->find(x->type->slice_type)) {
        Object slice;
        slice.id = x->type->slice_type;
        slice.parent = x->parent;
        slice.parent_relation = x->parent_relation;
        slice.area = x->area;
        scene->add_object(slice, "slice_obj");
      }
      break;
    }
    case ActionKind::kCrack:
      x->state.cracked = true;
      break;
    case ActionKind::kPour: {
      Object* y = scene->find(a.target);
      if (y && y->type->has(kFillable)) y->state.fill = x->state.fill;
      x->state.fill = Fill::kEmpty;
      x->state.hot = false;
      break;
    }
  }
}

void apply_dynamics(Scene* scene) {
  bool faucet_on = false;
  for (const auto& o : scene->objects()) {
    if (o.type->name == "Faucet" && o.state.on) faucet_on = true;
  }
  std::vector<std::string> ids;
  for (const auto& o : scene->objects()) ids.push_back(o.id);
  for (const auto& id : ids) {
    Object* o = scene->find(id);
    const std::string& t = o->type->name;
    if (!o->state.on && t != "Sink") continue;
    if (t == "Sink" && faucet_on) {
      for (const auto& c : scene->children(id)) {
        Object* x = scene->find(c);
        if (x->type->has(kFillable)) x->state.fill = Fill::kWater;
        if (x->type->has(kDirtyable)) x->state.dirty = false;
      }
    } else if (t == "CoffeeMachine") {
      for (const auto& c : scene->children(id)) {
        Object* x = scene->find(c);
        if (x->type->has(kFillable) && x->state.fill == Fill::kEmpty) {
          x->state.fill = Fill::kCoffee;
          x->state.hot = true;
        }
      }
    } else if (t == "Microwave" && !o->state.open) {
      for (auto& x : ids) {
        Object* y = scene->find(x);
        if (!scene->nested_in(x, id)) continue;
        if (y->type->has(kCookable)) y->state.cooked = true;
        if (y->type->has(kFillable) && y->state.fill != Fill::kEmpty) y->state.hot = true;
      }
    } else if (t == "StoveBurner") {
      for (const auto& c : scene->children(id)) {
        Object* p = scene->find(c);
        if (p->type->has(kFillable) && p->state.fill != Fill::kEmpty) p->state.hot = true;
        for (auto& x : ids) {
          Object* y = scene->find(x);
          if (!scene->nested_in(x, c) || !y->type->has(kCookable)) continue;
          if (y->type->has(kBreakable) && !y->state.cracked) continue;
          y->state.cooked = true;
        }
      }
    } else if (t == "Toaster") {
      for (const auto& c : scene->children(id)) {
        Object* x = scene->find(c);
        if (x->type->has(kCookable)) x->state.cooked = true;
      }
    }
  }
}

StepOutcome execute(Scene* scene, const Action& resolved) {
  StepOutcome out = check_preconditions(*scene, resolved);
  if (!out.ok) return out;
  apply_effects(scene, resolved);
  apply_dynamics(scene);
  return out;
}

int step_seconds(ActionKind kind) {
  switch (kind) {
    case ActionKind::kNavigate:
      return 8;
    case ActionKind::kPickUp:
    case ActionKind::kPutOn:
    case ActionKind::kPutIn:
      return 3;
    case ActionKind::kSlice:
    case ActionKind::kPour:
      return 4;
    default:
      return 2;
  }
}

std::string format_clock(int seconds) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "%02d:%02d", seconds / 60, seconds % 60);
  return buf;
}

}  // namespace cohex::datagen
