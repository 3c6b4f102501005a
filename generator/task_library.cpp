#include "generator/task_library.h"

#include <algorithm>
#include <filesystem>
#include <map>

#include "core/error.h"
#include "core/json_fields.h"

namespace cohex::generator {

using rules::find_type;
using rules::holds_in;
using rules::kFloorId;
using rules::kReceptacle;
using rules::Object;
using rules::parse_action;
using rules::parse_proposition;
using rules::parse_relation;
using rules::plan_text;
using rules::Pred;
using rules::Relation;
using rules::set_state_word;
using rules::SpatialEdge;
using rules::type_of_id;

namespace {

// Reads {"id", "type", "area", "on" | "in", "states"} into an object spec (placement is
// resolved once every object is known).
struct ObjectSpec {
  Object object;
  std::string on;
  std::string in;
  std::vector<std::string> states;
};

ObjectSpec read_object(const Json& j, const std::string& where) {
  JsonFields f(j, where);
  ObjectSpec spec;
  f.require("id", &spec.object.id);
  std::string type;
  f.get("type", &type);
  f.get("area", &spec.object.area);
  f.get("on", &spec.on);
  f.get("in", &spec.in);
  f.get("states", &spec.states);
  f.finish();
  if (!type.empty()) {
    spec.object.type = find_type(type);
    if (!spec.object.type) throw UserError(where + ": unknown ai2thor type \"" + type + "\"");
  } else {
    spec.object.type = type_of_id(spec.object.id);
    if (!spec.object.type) {
      throw UserError(where + ": object \"" + spec.object.id +
                      "\": its id names no known ai2thor type (give \"type\")");
    }
  }
  if (!spec.on.empty() && !spec.in.empty()) {
    throw UserError(where + ": object \"" + spec.object.id + "\" has both \"on\" and \"in\"");
  }
  return spec;
}

std::vector<ObjectSpec> read_objects(const Json& doc, const std::string& where) {
  std::vector<ObjectSpec> out;
  auto it = doc.find("objects");
  if (it == doc.end()) return out;
  if (!it->is_array()) throw UserError(where + ": \"objects\" must be an array");
  for (size_t i = 0; i < it->size(); ++i) {
    out.push_back(read_object((*it)[i], where + ": objects[" + std::to_string(i) + "]"));
  }
  return out;
}

std::vector<SpatialEdge> read_relations(const Json& doc, const std::string& where) {
  std::vector<SpatialEdge> out;
  auto it = doc.find("relations");
  if (it == doc.end()) return out;
  if (!it->is_array()) throw UserError(where + ": \"relations\" must be an array");
  for (size_t i = 0; i < it->size(); ++i) {
    const Json& r = (*it)[i];
    std::string w = where + ": relations[" + std::to_string(i) + "]";
    if (!r.is_array() || r.size() != 3 || !r[0].is_string() || !r[1].is_string() ||
        !r[2].is_string()) {
      throw UserError(w + ": expected [object, relation, object]");
    }
    auto rel = parse_relation(r[1].get<std::string>());
    if (!rel || *rel == Relation::kInside || *rel == Relation::kOnTop) {
      throw UserError(w +
                      ": relation must be left_of, right_of or beside (support comes from "
                      "\"on\"/\"in\")");
    }
    out.push_back({r[0].get<std::string>(), *rel, r[2].get<std::string>()});
  }
  return out;
}

Scene build_scene(const std::vector<ObjectSpec>& specs,
                  const std::vector<SpatialEdge>& relations,
                  const std::string& where) {
  Scene scene;
  for (const auto& s : specs) scene.add_object(s.object, where);
  if (!scene.find(kFloorId)) {
    Object floor;
    floor.id = kFloorId;
    scene.add_object(floor, where);
  }
  for (const auto& s : specs) {
    Object* o = scene.find(s.object.id);
    std::string w = where + ": object \"" + o->id + "\"";
    for (const auto& word : s.states) {
      if (!set_state_word(*o->type, &o->state, word)) {
        throw UserError(w + ": state \"" + word + "\" does not apply to a " + o->type->name);
      }
    }
    const std::string& parent = s.on.empty() ? s.in : s.on;
    if (parent.empty()) {
      if (o->area.empty()) throw UserError(w + ": needs an \"area\" or a place (\"on\"/\"in\")");
      continue;
    }
    const Object* p = scene.find(parent);
    if (!p) throw UserError(w + ": its receptacle \"" + parent + "\" is not in the scene");
    if (!p->type->has(kReceptacle)) throw UserError(w + ": \"" + parent + "\" is not a receptacle");
    if (scene.nested_in(parent, o->id) || parent == o->id) {
      throw UserError(w + ": placement forms a cycle");
    }
    o->parent = parent;
    o->parent_relation = s.in.empty() ? Relation::kOnTop : Relation::kInside;
  }
  for (const auto& r : relations) {
    if (!scene.find(r.a) || !scene.find(r.b)) {
      throw UserError(where + ": relation between \"" + r.a + "\" and \"" + r.b +
                      "\" names an object that is not in the scene");
    }
    scene.add_spatial(r);
  }
  scene.set_robot("start", "");
  return scene;
}

std::vector<Action> read_plan(const std::vector<std::string>& steps, const std::string& where) {
  std::vector<Action> plan;
  for (size_t i = 0; i < steps.size(); ++i) {
    plan.push_back(parse_action(steps[i], where + ": plan[" + std::to_string(i) + "]"));
  }
  return plan;
}

std::vector<Proposition> read_goal(const std::vector<std::string>& goal, const std::string& where) {
  std::vector<Proposition> out;
  for (size_t i = 0; i < goal.size(); ++i) {
    Proposition p = parse_proposition(goal[i], where + ": goal[" + std::to_string(i) + "]");
    if (static_cast<int>(p.pred) > static_cast<int>(Pred::kBeside)) {
      throw UserError(where + ": goal[" + std::to_string(i) + "]: \"" + goal[i] +
                      "\" is not a scene fact");
    }
    out.push_back(p);
  }
  return out;
}

}  // namespace

TaskSpec parse_task(const Json& doc, const std::string& source) {
  JsonFields f(doc, source);
  TaskSpec task;
  task.source = source;
  f.require("name", &task.name);
  f.require("task_type", &task.task_type);
  std::string description;
  f.get("description", &description);
  std::vector<std::string> plan_text, goal_text;
  f.get("plan", &plan_text);
  f.get("goal", &goal_text);
  const Json& distractors = f.object("distractors");
  {
    JsonFields d(distractors, source + ": distractors");
    d.get("types", &task.distractor_types);
    d.get("surfaces", &task.distractor_surfaces);
    d.finish();
    for (const auto& t : task.distractor_types) {
      if (!find_type(t)) throw UserError(source + ": distractors: unknown type \"" + t + "\"");
    }
  }
  auto base_objects = read_objects(doc, source);
  auto base_relations = read_relations(doc, source);
  Json variants_json = Json::array();
  f.get("variants", &variants_json);
  Json ignored;
  f.get("relations", &ignored);
  f.get("objects", &ignored);
  f.finish();
  if (task.task_type.empty() || task.task_type.find('-') != std::string::npos) {
    throw UserError(source + ": \"task_type\" must be a camel-case word like boilWater");
  }
  if (!variants_json.is_array() || variants_json.empty()) {
    throw UserError(source + ": \"variants\" must be a non-empty array");
  }
  for (size_t i = 0; i < variants_json.size(); ++i) {
    std::string where = source + ": variants[" + std::to_string(i) + "]";
    const Json& v = variants_json[i];
    JsonFields vf(v, where);
    TaskVariant variant;
    vf.require("id", &variant.id);
    std::vector<std::string> vplan = plan_text, vgoal = goal_text;
    vf.get("plan", &vplan);
    vf.get("goal", &vgoal);
    vf.get("objects", &ignored);
    vf.get("relations", &ignored);
    vf.finish();
    where = source + ": variant \"" + variant.id + "\"";
    auto objects = base_objects;
    for (auto& o : read_objects(v, where)) {
      auto same = std::find_if(objects.begin(), objects.end(),
                               [&](const ObjectSpec& b) { return b.object.id == o.object.id; });
      if (same != objects.end()) {
        *same = o;
      } else {
        objects.push_back(o);
      }
    }
    auto relations = base_relations;
    for (auto& r : read_relations(v, where)) relations.push_back(r);
    variant.scene = build_scene(objects, relations, where);
    if (vplan.empty()) throw UserError(where + ": no \"plan\"");
    if (vgoal.empty()) throw UserError(where + ": no \"goal\"");
    variant.plan = read_plan(vplan, where);
    variant.goal = read_goal(vgoal, where);
    for (const auto& other : task.variants) {
      if (other.id == variant.id) throw UserError(where + ": duplicate variant id");
    }
    task.variants.push_back(std::move(variant));
  }
  return task;
}

TaskSpec read_task_file(const std::string& path) { return parse_task(read_json_file(path), path); }

std::vector<TaskSpec> read_task_library(const std::string& dir) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw UserError(dir + ": task library folder not found");
  std::vector<std::string> files;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.path().extension() == ".json") files.push_back(e.path().string());
  }
  std::sort(files.begin(), files.end());
  if (files.empty()) throw UserError(dir + ": no task files (*.json)");
  std::vector<TaskSpec> library;
  for (const auto& file : files) {
    TaskSpec t = read_task_file(file);
    for (const auto& other : library) {
      if (other.name == t.name || other.task_type == t.task_type) {
        throw UserError(file + ": task \"" + t.name + "\" is also defined in " + other.source);
      }
    }
    library.push_back(std::move(t));
  }
  return library;
}

const TaskSpec* find_task(const std::vector<TaskSpec>& library, const std::string& key) {
  for (const auto& t : library) {
    if (t.name == key || t.task_type == key) return &t;
  }
  return nullptr;
}

std::vector<Proposition> unmet_goal(const Scene& scene, const std::vector<Proposition>& goal) {
  std::vector<Proposition> out;
  for (const auto& g : goal) {
    if (!holds_in(scene, g)) out.push_back(g);
  }
  return out;
}

}  // namespace cohex::generator
