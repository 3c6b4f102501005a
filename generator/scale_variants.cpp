#include "generator/scale_variants.h"

#include <algorithm>
#include <map>
#include <set>

#include "generator/episode.h"
#include "generator/rng.h"

namespace cohex::generator {

using rules::ActionKind;
using rules::kFloorId;
using rules::SpatialEdge;

const std::vector<std::vector<std::string>>& interchangeable_types() {
  // Same affordances where the plan needs them (a kettle holds water but nothing else: the
  // simulator rejects a variant whose plan puts something in it).
  static const std::vector<std::vector<std::string>> kSets = {
      {"Pot", "Kettle"},
      {"Mug", "Cup"},
      {"Knife", "ButterKnife"},
      {"Spatula", "Spoon", "Fork"},
      {"SaltShaker", "PepperShaker"},
      {"Apple", "Tomato"},
      {"Book", "RemoteControl", "KeyChain", "Watch"},
      {"DiningTable", "CoffeeTable", "SideTable"},
  };
  return kSets;
}

namespace {

using Rename = std::vector<std::pair<std::string, std::string>>;

std::string mapped(const std::map<std::string, std::string>& m, const std::string& id) {
  auto it = m.find(id);
  return it == m.end() ? id : it->second;
}

// The number of an instance id ("StoveBurner-4" → "4"), "" for an unnumbered id.
std::string instance_suffix(const std::string& id) {
  size_t dash = id.rfind('-');
  return dash == std::string::npos ? "" : id.substr(dash);
}

// Ids the plan or the goal name, and the receptacles that hold something.
std::set<std::string> used_ids(const TaskVariant& v) {
  std::set<std::string> out;
  for (const Action& a : v.plan) {
    out.insert(a.object);
    if (!a.target.empty()) out.insert(a.target);
  }
  for (const Proposition& p : v.goal) {
    out.insert(p.objects.begin(), p.objects.end());
    for (const Action& a : p.actions) {
      out.insert(a.object);
      if (!a.target.empty()) out.insert(a.target);
    }
  }
  for (const Object& o : v.scene.objects()) {
    if (!o.parent.empty()) out.insert(o.parent);
  }
  return out;
}

// One choice among alternatives: the identity or one rename (a swap or a substitution).
struct Slot {
  std::vector<Rename> options;  // options[0] is the identity (empty)
};

// Swaps of two instances of a numbered type, at least one of them used.
std::vector<Slot> renumber_slots(const TaskVariant& v) {
  std::map<std::string, std::vector<std::string>> by_type;
  for (const Object& o : v.scene.objects()) {
    if (!instance_suffix(o.id).empty()) by_type[o.type->name].push_back(o.id);
  }
  const auto used = used_ids(v);
  std::vector<Slot> out;
  for (const auto& [type, ids] : by_type) {
    if (ids.size() < 2) continue;
    Slot slot;
    slot.options.push_back({});
    for (size_t i = 0; i < ids.size(); ++i) {
      for (size_t j = i + 1; j < ids.size(); ++j) {
        if (!used.count(ids[i]) && !used.count(ids[j])) continue;
        slot.options.push_back({{ids[i], ids[j]}, {ids[j], ids[i]}});
      }
    }
    if (slot.options.size() > 1) out.push_back(std::move(slot));
  }
  return out;
}

// Substitutions of a used object by an interchangeable type the task's name does not name.
std::vector<Slot> substitution_slots(const TaskSpec& task, const TaskVariant& v) {
  const auto used = used_ids(v);
  std::vector<Slot> out;
  for (const Object& o : v.scene.objects()) {
    if (!used.count(o.id)) continue;
    if (task.name.find(o.type->display) != std::string::npos) continue;
    for (const auto& set : interchangeable_types()) {
      if (std::find(set.begin(), set.end(), o.type->name) == set.end()) continue;
      Slot slot;
      slot.options.push_back({});
      for (const std::string& other : set) {
        if (other == o.type->name) continue;
        std::string id = other + instance_suffix(o.id);
        Rename r = {{o.id, id}};
        if (v.scene.find(id)) r.push_back({id, o.id});  // both in the scene: they trade places
        // Bare type arguments ("(navigate_to_obj, Mug)") follow the object.
        if (id != other && !v.scene.find(o.type->name)) r.push_back({o.type->name, other});
        slot.options.push_back(std::move(r));
      }
      if (slot.options.size() > 1) out.push_back(std::move(slot));
    }
  }
  return out;
}

// Fixed objects (furniture, appliances) that neither the plan nor the goal names, in scene
// order: where an optional waypoint may lead.
std::vector<std::string> waypoint_objects(const TaskVariant& v) {
  const auto used = used_ids(v);
  std::vector<std::string> out;
  for (const Object& o : v.scene.objects()) {
    if (o.type->fixed() && o.id != kFloorId && !used.count(o.id)) out.push_back(o.id);
  }
  return out;
}

bool shares_id(const Action& a, const Action& b) {
  for (const std::string& x : {a.object, a.target}) {
    if (!x.empty() && (x == b.object || x == b.target)) return true;
  }
  return false;
}

}  // namespace

TaskVariant rename_variant(const TaskVariant& variant,
                           const Rename& rename,
                           const std::string& where) {
  std::map<std::string, std::string> m(rename.begin(), rename.end());
  TaskVariant out;
  out.id = variant.id;
  for (const Object& o : variant.scene.objects()) {
    Object r = o;
    r.id = mapped(m, o.id);
    r.parent = mapped(m, o.parent);
    if (r.id != o.id) r.type = nullptr;  // from the new id
    out.scene.add_object(r, where);
  }
  for (const SpatialEdge& e : variant.scene.spatial()) {
    out.scene.add_spatial({mapped(m, e.a), e.relation, mapped(m, e.b)});
  }
  out.scene.set_robot(variant.scene.robot_area(), mapped(m, variant.scene.robot_at()));
  auto act = [&](Action a) {
    a.object = mapped(m, a.object);
    if (!a.target.empty()) a.target = mapped(m, a.target);
    return a;
  };
  for (const Action& a : variant.plan) out.plan.push_back(act(a));
  for (Proposition p : variant.goal) {
    for (std::string& id : p.objects) id = mapped(m, id);
    for (Action& a : p.actions) a = act(a);
    out.goal.push_back(std::move(p));
  }
  return out;
}

std::vector<TaskVariant> expand_variants(const TaskSpec& task, const VariantExpansion& opt) {
  std::vector<TaskVariant> out = task.variants;
  const size_t cap = static_cast<size_t>(std::max(1, opt.max_variants_per_task));
  if (out.size() >= cap) {
    out.resize(cap);
    return out;
  }
  // Every combination of the slots' options and one reordering (or none), per library variant,
  // visited in a seed-independent shuffled order and round-robin over the library's variants so
  // that a cap keeps a mix of them.
  struct Pending {
    const TaskVariant* base;
    std::vector<Slot> slots;
    std::vector<size_t> order;  // combination indices, shuffled
    size_t next = 0;
    size_t reorders;
    size_t navigations = 0;
    size_t waypoints = 1;  // 0: none, else (navigation, fixed object) - 1
  };
  std::vector<Pending> pending;
  for (const TaskVariant& v : task.variants) {
    Pending p{&v, {}, {}, 0, 1, 0, 1};
    if (opt.renumber_instances) {
      for (auto& s : renumber_slots(v)) p.slots.push_back(std::move(s));
    }
    if (opt.substitute_types) {
      for (auto& s : substitution_slots(task, v)) p.slots.push_back(std::move(s));
    }
    if (opt.reorder_steps) p.reorders = v.plan.size();  // 0: none, k: swap steps k-1 and k
    if (opt.insert_waypoints) {
      for (const Action& a : v.plan) p.navigations += a.kind == ActionKind::kNavigate;
      p.waypoints = 1 + p.navigations * waypoint_objects(v).size();
    }
    size_t combos = p.reorders * p.waypoints;
    for (const Slot& s : p.slots) combos = std::min<size_t>(combos * s.options.size(), 1u << 20);
    for (size_t i = 1; i < combos; ++i) p.order.push_back(i);  // 0 is the variant itself
    Rng rng(0x5ca1eULL + pending.size());
    rng.shuffle(&p.order);
    pending.push_back(std::move(p));
  }
  std::set<std::string> seen;
  for (const TaskVariant& v : out) seen.insert(v.id);
  bool progress = true;
  while (out.size() < cap && progress) {
    progress = false;
    for (Pending& p : pending) {
      while (p.next < p.order.size() && out.size() < cap) {
        size_t code = p.order[p.next++];
        size_t reorder = code % p.reorders;
        code /= p.reorders;
        size_t waypoint = code % p.waypoints;
        code /= p.waypoints;
        Rename rename;
        std::string id = p.base->id;
        for (const Slot& s : p.slots) {
          const Rename& r = s.options[code % s.options.size()];
          code /= s.options.size();
          if (r.empty()) continue;
          rename.insert(rename.end(), r.begin(), r.end());
          id += "~" + r[0].first + "=" + r[0].second;
        }
        TaskVariant v;
        try {
          v = rename_variant(*p.base, rename, task.source + ": variant \"" + id + "\"");
        } catch (const std::exception&) {
          continue;  // two objects would share a display name
        }
        if (reorder > 0) {
          const Action& a = v.plan[reorder - 1];
          const Action& b = v.plan[reorder];
          if (shares_id(a, b) || a == b) continue;
          std::swap(v.plan[reorder - 1], v.plan[reorder]);
          id += "~swap-" + std::to_string(reorder);
        }
        if (waypoint > 0) {
          // Before the k-th navigation, a move to the w-th fixed object the plan does not use.
          const std::vector<std::string> ws = waypoint_objects(v);
          if (ws.empty()) continue;
          size_t k = (waypoint - 1) / ws.size(), w = (waypoint - 1) % ws.size(), seen_nav = 0;
          for (size_t s = 0; s < v.plan.size(); ++s) {
            if (v.plan[s].kind != ActionKind::kNavigate || seen_nav++ != k) continue;
            Action a;
            a.kind = ActionKind::kNavigate;
            a.object = ws[w];
            v.plan.insert(v.plan.begin() + static_cast<long>(s), a);
            id += "~via-" + ws[w] + "-" + std::to_string(s);
            break;
          }
        }
        v.id = id;
        if (seen.count(id) || !run_episode(v.scene, v.plan, v.goal).goal_reached()) continue;
        seen.insert(id);
        out.push_back(std::move(v));
        progress = true;
        break;  // round-robin: the next library variant's turn
      }
    }
  }
  return out;
}

}  // namespace cohex::generator
