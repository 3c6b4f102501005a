#include "rules/world.h"

#include <algorithm>
#include <cctype>
#include <map>

#include "core/error.h"

namespace cohex::rules {

const char* const kGripperId = "RobotGripper";
const char* const kFloorId = "Floor";

const char* relation_name(Relation r) {
  switch (r) {
    case Relation::kInside:
      return "inside";
    case Relation::kOnTop:
      return "on_top";
    case Relation::kLeftOf:
      return "left_of";
    case Relation::kRightOf:
      return "right_of";
    case Relation::kBeside:
      return "beside";
  }
  return "?";
}

std::optional<Relation> parse_relation(const std::string& s) {
  for (Relation r : {Relation::kInside, Relation::kOnTop, Relation::kLeftOf, Relation::kRightOf,
                     Relation::kBeside}) {
    if (s == relation_name(r)) return r;
  }
  return std::nullopt;
}

namespace {

constexpr unsigned kContainer = kPickupable | kReceptacle | kDirtyable;

// The catalogue. Affordances as ai2thor's object metadata reports them for these types, with
// three simplifications that REFLECT's tasks rely on: the stove burner is toggled directly (no
// knob linkage), single-slot appliances hold one object (REFLECT's "occupied" failures), and a
// plate carries what lies on it (heat potato picks the plate up with the potato on it).
std::vector<ObjectType> make_types() {
  auto t = [](std::string name, std::string display, unsigned aff, Holds holds = Holds::kNothing,
              int capacity = 0, bool carrier = false, std::string slice = "") {
    ObjectType type;
    type.name = std::move(name);
    type.display = std::move(display);
    type.affordances = aff;
    type.holds = holds;
    type.capacity = capacity;
    type.carrier = carrier;
    type.slice_type = std::move(slice);
    return type;
  };
  return {
      // Containers and dishes.
      t("Pot", "pot", kContainer | kFillable, Holds::kInside),
      t("Pan", "pan", kContainer, Holds::kInside),
      t("Mug", "mug", kContainer | kFillable, Holds::kInside),
      t("Cup", "cup", kContainer | kFillable, Holds::kInside),
      t("Bowl", "bowl", kContainer | kFillable, Holds::kInside),
      t("Kettle", "kettle", kPickupable | kFillable),
      t("Plate", "plate", kPickupable | kReceptacle | kDirtyable, Holds::kOnTop, 0, true),
      // Food.
      t("Potato", "potato", kPickupable | kSliceable | kCookable, Holds::kNothing, 0, false,
        "PotatoSliced"),
      t("PotatoSliced", "potato slice", kPickupable | kCookable),
      t("Egg", "egg", kPickupable | kSliceable | kBreakable | kCookable),
      t("Bread", "bread", kPickupable | kSliceable, Holds::kNothing, 0, false, "BreadSliced"),
      t("BreadSliced", "bread slice", kPickupable | kCookable),
      t("Lettuce", "lettuce", kPickupable | kSliceable, Holds::kNothing, 0, false, "LettuceSliced"),
      t("LettuceSliced", "lettuce slice", kPickupable),
      t("Tomato", "tomato", kPickupable | kSliceable, Holds::kNothing, 0, false, "TomatoSliced"),
      t("TomatoSliced", "tomato slice", kPickupable),
      t("Apple", "apple", kPickupable | kSliceable, Holds::kNothing, 0, false, "AppleSliced"),
      t("AppleSliced", "apple slice", kPickupable),
      // Utensils and small things.
      t("Knife", "knife", kPickupable),
      t("ButterKnife", "butter knife", kPickupable),
      t("Spatula", "spatula", kPickupable),
      t("Spoon", "spoon", kPickupable),
      t("Fork", "fork", kPickupable),
      t("SaltShaker", "salt shaker", kPickupable),
      t("PepperShaker", "pepper shaker", kPickupable),
      t("DishSponge", "dish sponge", kPickupable),
      t("Book", "book", kPickupable),
      t("RemoteControl", "remote control", kPickupable),
      t("KeyChain", "keychain", kPickupable),
      t("Watch", "watch", kPickupable),
      t("Laptop", "laptop", kPickupable | kOpenable | kToggleable),
      // Appliances and fixtures.
      t("Faucet", "faucet", kToggleable),
      t("Sink", "sink", kReceptacle, Holds::kInside),
      t("StoveBurner", "stove burner", kReceptacle | kToggleable, Holds::kOnTop, 1),
      t("StoveKnob", "stove knob", kToggleable),
      t("Microwave", "microwave", kReceptacle | kOpenable | kToggleable, Holds::kInside, 1),
      t("Fridge", "fridge", kReceptacle | kOpenable, Holds::kInside),
      t("CoffeeMachine", "coffee machine", kReceptacle | kToggleable, Holds::kInside, 1),
      t("Toaster", "toaster", kReceptacle | kToggleable, Holds::kInside, 1),
      t("Television", "television", kToggleable),
      t("HousePlant", "house plant", kFillable),
      t("GarbageCan", "garbage can", kReceptacle, Holds::kInside),
      t("Cabinet", "cabinet", kReceptacle | kOpenable, Holds::kInside),
      // Furniture.
      t("CounterTop", "countertop", kReceptacle, Holds::kOnTop),
      t("DiningTable", "dining table", kReceptacle, Holds::kOnTop),
      t("CoffeeTable", "coffee table", kReceptacle, Holds::kOnTop),
      t("SideTable", "side table", kReceptacle, Holds::kOnTop),
      t("TVStand", "tv stand", kReceptacle, Holds::kOnTop),
      t("Sofa", "sofa", kReceptacle, Holds::kOnTop),
      t("ArmChair", "armchair", kReceptacle, Holds::kOnTop),
      t("Shelf", "shelf", kReceptacle, Holds::kOnTop),
      t("Floor", "floor", kReceptacle, Holds::kOnTop),
  };
}

const char* const kOrdinals[] = {"first", "second",  "third",  "fourth", "fifth",
                                 "sixth", "seventh", "eighth", "ninth",  "tenth"};

std::string split_camel(const std::string& name) {
  std::string out;
  for (size_t i = 0; i < name.size(); ++i) {
    char c = name[i];
    bool upper = std::isupper(static_cast<unsigned char>(c)) != 0;
    if (upper && i > 0 && std::islower(static_cast<unsigned char>(name[i - 1]))) out += ' ';
    out += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  }
  return out;
}

}  // namespace

const std::vector<ObjectType>& object_types() {
  static const std::vector<ObjectType> kTypes = make_types();
  return kTypes;
}

const ObjectType* find_type(const std::string& name) {
  const std::string& n = name == "SinkBasin" ? std::string("Sink") : name;
  for (const auto& t : object_types()) {
    if (t.name == n) return &t;
  }
  return nullptr;
}

std::string type_name_of_id(const std::string& id) {
  auto dash = id.rfind('-');
  if (dash != std::string::npos && dash + 1 < id.size() &&
      std::all_of(id.begin() + static_cast<long>(dash) + 1, id.end(),
                  [](unsigned char c) { return std::isdigit(c) != 0; })) {
    return id.substr(0, dash);
  }
  return id;
}

const ObjectType* type_of_id(const std::string& id) { return find_type(type_name_of_id(id)); }

std::string display_name(const std::string& id) {
  if (id == kGripperId) return "robot gripper";
  std::string type_name = type_name_of_id(id);
  const ObjectType* type = find_type(type_name);
  std::string base = type ? type->display : split_camel(type_name);
  if (type_name.size() < id.size()) {
    int n = std::stoi(id.substr(type_name.size() + 1));
    if (n >= 1 && n <= 10) return std::string(kOrdinals[n - 1]) + " " + base;
    return base + " " + std::to_string(n);
  }
  return base;
}

std::vector<std::string> state_words(const ObjectType& type, const ObjectState& s, bool all) {
  std::vector<std::string> w;
  if (type.has(kOpenable)) w.push_back(s.open ? "open" : "closed");
  if (type.has(kToggleable)) w.push_back(s.on ? "on" : "off");
  if (type.has(kFillable)) {
    w.push_back(s.fill == Fill::kWater    ? "filled_water"
                : s.fill == Fill::kCoffee ? "filled_coffee"
                                          : "empty");
  }
  if (type.has(kDirtyable)) w.push_back(s.dirty ? "dirty" : "clean");
  // The authors' observations show an egg's slicing and cracking state always, other
  // sliceables only once sliced ("bread (sliced)").
  if (type.has(kSliceable)) {
    if (s.sliced) {
      w.push_back("sliced");
    } else if (all || type.has(kBreakable)) {
      w.push_back("not_sliced");
    }
  }
  if (type.has(kBreakable)) w.push_back(s.cracked ? "cracked" : "not_cracked");
  if (type.has(kCookable)) {
    if (s.cooked) {
      w.push_back("cooked");
    } else if (all) {
      w.push_back("not_cooked");
    }
  }
  if (all && s.hot) w.push_back("hot");
  return w;
}

std::optional<bool> state_word_holds(const ObjectType& type,
                                     const ObjectState& s,
                                     const std::string& word) {
  if (word == "open" || word == "closed") {
    if (!type.has(kOpenable)) return std::nullopt;
    return s.open == (word == "open");
  }
  if (word == "on" || word == "off") {
    if (!type.has(kToggleable)) return std::nullopt;
    return s.on == (word == "on");
  }
  if (word == "filled_water" || word == "filled_coffee" || word == "empty") {
    if (!type.has(kFillable)) return std::nullopt;
    Fill f = word == "filled_water"    ? Fill::kWater
             : word == "filled_coffee" ? Fill::kCoffee
                                       : Fill::kEmpty;
    return s.fill == f;
  }
  if (word == "clean" || word == "dirty") {
    if (!type.has(kDirtyable)) return std::nullopt;
    return s.dirty == (word == "dirty");
  }
  if (word == "sliced" || word == "not_sliced") {
    if (!type.has(kSliceable)) return std::nullopt;
    return s.sliced == (word == "sliced");
  }
  if (word == "cracked" || word == "not_cracked") {
    if (!type.has(kBreakable)) return std::nullopt;
    return s.cracked == (word == "cracked");
  }
  if (word == "cooked" || word == "not_cooked") {
    if (!type.has(kCookable)) return std::nullopt;
    return s.cooked == (word == "cooked");
  }
  if (word == "hot") {
    if (!type.has(kFillable)) return std::nullopt;
    return s.hot;
  }
  return std::nullopt;
}

bool set_state_word(const ObjectType& type, ObjectState* s, const std::string& word) {
  if (!state_word_holds(type, *s, word).has_value()) return false;
  if (word == "open" || word == "closed") s->open = word == "open";
  if (word == "on" || word == "off") s->on = word == "on";
  if (word == "filled_water") s->fill = Fill::kWater;
  if (word == "filled_coffee") s->fill = Fill::kCoffee;
  if (word == "empty") s->fill = Fill::kEmpty;
  if (word == "clean" || word == "dirty") s->dirty = word == "dirty";
  if (word == "sliced" || word == "not_sliced") s->sliced = word == "sliced";
  if (word == "cracked" || word == "not_cracked") s->cracked = word == "cracked";
  if (word == "cooked" || word == "not_cooked") s->cooked = word == "cooked";
  if (word == "hot") s->hot = true;
  return true;
}

bool state_words_conflict(const std::string& a, const std::string& b) {
  if (a == b) return false;
  static const std::vector<std::vector<std::string>> kGroups = {
      {"open", "closed"},
      {"on", "off"},
      {"filled_water", "filled_coffee", "empty"},
      {"clean", "dirty"},
      {"sliced", "not_sliced"},
      {"cracked", "not_cracked"},
      {"cooked", "not_cooked"}};
  for (const auto& g : kGroups) {
    bool has_a = std::find(g.begin(), g.end(), a) != g.end();
    bool has_b = std::find(g.begin(), g.end(), b) != g.end();
    if (has_a && has_b) return true;
  }
  return false;
}

std::string state_phrase(const std::string& word) {
  static const std::map<std::string, std::string> kPhrases = {
      {"on", "turned on"},
      {"off", "turned off"},
      {"filled_water", "filled with water"},
      {"filled_coffee", "filled with coffee"},
      {"not_sliced", "not sliced"},
      {"not_cracked", "not cracked"},
      {"not_cooked", "not cooked"}};
  auto it = kPhrases.find(word);
  return it == kPhrases.end() ? word : it->second;
}

// ---- Scene ----

void Scene::add_object(Object object, const std::string& where) {
  if (object.id.empty()) throw UserError(where + ": object without an id");
  if (find(object.id)) throw UserError(where + ": duplicate object id \"" + object.id + "\"");
  if (!object.type) object.type = type_of_id(object.id);
  if (!object.type) {
    throw UserError(where + ": object \"" + object.id + "\" has an unknown ai2thor type \"" +
                    type_name_of_id(object.id) + "\"");
  }
  std::string name = display_name(object.id);
  for (const auto& o : objects_) {
    if (display_name(o.id) == name) {
      throw UserError(where + ": objects \"" + o.id + "\" and \"" + object.id +
                      "\" would both be called \"" + name + "\"");
    }
  }
  objects_.push_back(std::move(object));
}

Object* Scene::find(const std::string& id) {
  for (auto& o : objects_) {
    if (o.id == id) return &o;
  }
  return nullptr;
}

const Object* Scene::find(const std::string& id) const {
  for (const auto& o : objects_) {
    if (o.id == id) return &o;
  }
  return nullptr;
}

std::string Scene::resolve(const std::string& arg) const {
  if (find(arg)) return arg;
  const ObjectType* type = find_type(arg);
  if (!type) return "";
  std::string first;
  for (const auto& o : objects_) {
    if (o.type != type) continue;
    if (!robot_area_.empty() && area_of(o.id) == robot_area_) return o.id;
    if (first.empty()) first = o.id;
  }
  return first;
}

std::vector<std::string> Scene::children(const std::string& id) const {
  std::vector<std::string> out;
  for (const auto& o : objects_) {
    if (o.parent == id && held_ != o.id) out.push_back(o.id);
  }
  return out;
}

std::string Scene::area_of(const std::string& id) const {
  const Object* o = find(id);
  for (int depth = 0; o && depth < 32; ++depth) {
    if (o->id == held_) return robot_area_;
    if (o->parent.empty() || o->parent == kFloorId) return o->area;
    o = find(o->parent);
  }
  return "";
}

bool Scene::enclosed(const std::string& id) const {
  const Object* o = find(id);
  for (int depth = 0; o && depth < 32; ++depth) {
    if (o->parent.empty()) return false;
    const Object* p = find(o->parent);
    if (!p) return false;
    if (p->type->has(kOpenable) && !p->state.open) return true;
    o = p;
  }
  return false;
}

bool Scene::reachable(const std::string& id) const {
  if (!find(id)) return false;
  if (id == held_) return true;
  if (enclosed(id)) return false;
  return !robot_area_.empty() && area_of(id) == robot_area_;
}

bool Scene::nested_in(const std::string& id, const std::string& ancestor) const {
  const Object* o = find(id);
  for (int depth = 0; o && depth < 32; ++depth) {
    if (o->parent.empty()) return false;
    if (o->parent == ancestor) return true;
    o = find(o->parent);
  }
  return false;
}

void Scene::remove_spatial(const std::string& id) {
  spatial_.erase(std::remove_if(spatial_.begin(), spatial_.end(),
                                [&](const SpatialEdge& e) { return e.a == id || e.b == id; }),
                 spatial_.end());
}

void Scene::hold(const std::string& id) {
  Object* o = find(id);
  if (!o) return;
  o->parent.clear();
  held_ = id;
  remove_spatial(id);
}

void Scene::place(const std::string& id, const std::string& receptacle, Relation relation) {
  Object* o = find(id);
  if (!o) return;
  if (held_ == id) held_.clear();
  o->parent = receptacle;
  o->parent_relation = relation;
  remove_spatial(id);
}

void Scene::drop_held() {
  if (held_.empty()) return;
  Object* o = find(held_);
  held_.clear();
  if (!o) return;
  o->parent = kFloorId;
  o->parent_relation = Relation::kOnTop;
  o->area = robot_area_;
}

std::vector<GraphEdge> Scene::edges() const {
  std::vector<GraphEdge> out;
  for (const auto& o : objects_) {
    if (o.id == held_) {
      out.push_back({o.id, Relation::kInside, kGripperId, false});
      continue;
    }
    if (o.parent.empty()) continue;
    out.push_back({o.id, o.parent_relation, o.parent, false});
    // Nesting: what lies in or on something that is inside a receptacle is inside it too.
    const Object* cur = find(o.parent);
    for (int depth = 0; cur && !cur->parent.empty() && depth < 32; ++depth) {
      if (cur->parent_relation == Relation::kInside) {
        out.push_back({o.id, Relation::kInside, cur->parent, true});
      }
      cur = find(cur->parent);
    }
  }
  for (const auto& e : spatial_) out.push_back({e.a, e.relation, e.b, false});
  return out;
}

Json Scene::to_json() const {
  Json nodes = Json::array();
  nodes.push_back({{"id", kGripperId},
                   {"name", "robot gripper"},
                   {"type", "RobotGripper"},
                   {"states", Json::array()}});
  for (const auto& o : objects_) {
    Json states = Json::array();
    for (const auto& w : state_words(*o.type, o.state, false)) states.push_back(state_phrase(w));
    nodes.push_back(
        {{"id", o.id}, {"name", display_name(o.id)}, {"type", o.type->name}, {"states", states}});
  }
  Json edges = Json::array();
  for (const auto& e : this->edges()) {
    edges.push_back(
        {{"source", e.source}, {"relation", relation_name(e.relation)}, {"target", e.target}});
  }
  return {{"nodes", nodes}, {"edges", edges}};
}

}  // namespace cohex::rules
