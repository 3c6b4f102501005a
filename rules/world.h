#pragma once
// The symbolic household of the counterfactual generator: the ai2thor object
// types that the RoboFail tasks use, their affordances and states, the support and spatial
// relations between objects, and the robot's single gripper. The semantics follow ai2thor's
// object metadata (pickupable, receptacle, openable, toggleable, fillable, sliceable,
// breakable, cookable, dirtyable) as REFLECT's task definitions exercise them.

#include <optional>
#include <string>
#include <vector>

#include "core/json_fields.h"

namespace cohex::rules {

/// ai2thor affordance flags (object metadata booleans).
enum Affordance : unsigned {
  kPickupable = 1u << 0,
  kReceptacle = 1u << 1,
  kOpenable = 1u << 2,
  kToggleable = 1u << 3,
  kFillable = 1u << 4,
  kSliceable = 1u << 5,
  kBreakable = 1u << 6,
  kCookable = 1u << 7,
  kDirtyable = 1u << 8,
};

/// How a receptacle holds what is put into it: ai2thor reports both as parentReceptacles; the
/// authors' observations say "inside" for containers and "on top of" for surfaces.
enum class Holds { kNothing, kOnTop, kInside };

/// A support relation or a spatial relation between two objects (scene-graph edge labels).
/// below/above are the inverse readings of on top of and are only a rendering choice.
enum class Relation { kInside, kOnTop, kLeftOf, kRightOf, kBeside };

/// "inside", "on_top", "left_of", "right_of", "beside".
const char* relation_name(Relation r);
/// Parses a relation_name(); nullopt for anything else.
std::optional<Relation> parse_relation(const std::string& s);

/// One ai2thor object type.
struct ObjectType {
  std::string name;               // ai2thor type, e.g. "StoveBurner"
  std::string display;            // as the authors' sentences name it, e.g. "stove burner"
  unsigned affordances = 0;       // Affordance flags
  Holds holds = Holds::kNothing;  // how it holds objects (receptacles only)
  int capacity = 0;               // objects it can hold at once; 0 = unlimited
  bool carrier = false;           // what lies on it moves with it and does not block pick-up
  std::string slice_type;         // the type slicing creates ("BreadSliced"), empty if none

  bool has(Affordance a) const { return (affordances & a) != 0; }
  bool fixed() const { return !has(kPickupable); }
};

/// The type named `name` (ai2thor spelling, also the aliases "SinkBasin" → Sink); nullptr when
/// the catalogue has none.
const ObjectType* find_type(const std::string& name);

/// Every type in the catalogue, in a fixed order.
const std::vector<ObjectType>& object_types();

/// The type part of an object id ("StoveBurner-4" → "StoveBurner", "Pot" → "Pot").
std::string type_name_of_id(const std::string& id);

/// The type of an object id, or nullptr (ids of objects outside the catalogue).
const ObjectType* type_of_id(const std::string& id);

/// The display name of an object id or bare type name: "StoveBurner-4" → "fourth stove
/// burner", "CounterTop" → "countertop", "BreadSliced" → "bread slice". Unknown types are
/// split at capitals and lower-cased ("TowelHolder" → "towel holder").
std::string display_name(const std::string& id);

/// What a fillable object holds.
enum class Fill { kEmpty, kWater, kCoffee };

/// The mutable state of one object; only the fields its affordances allow are meaningful.
struct ObjectState {
  bool open = false;         // openable
  bool on = false;           // toggleable
  Fill fill = Fill::kEmpty;  // fillable
  bool dirty = false;        // dirtyable
  bool sliced = false;       // sliceable
  bool cracked = false;      // breakable
  bool cooked = false;       // cookable (toasted for bread slices)
  bool hot = false;          // a liquid that was heated (not rendered; goals use it)
};

/// The state words of propositions, in rendering order ("open", "closed", "on", "off",
/// "filled_water", "filled_coffee", "empty", "clean", "dirty", "sliced", "not_sliced",
/// "cracked", "not_cracked", "cooked", "not_cooked", "hot"). `all` includes the words that the
/// authors' sentences never show (not_cooked, hot, not_sliced of non-egg sliceables).
std::vector<std::string> state_words(const ObjectType& type, const ObjectState& state, bool all);

/// Whether the state word holds; nullopt if the word does not apply to the type.
std::optional<bool> state_word_holds(const ObjectType& type,
                                     const ObjectState& state,
                                     const std::string& word);

/// Sets a state word (e.g. "open", "filled_water", "dirty"); false when the word does not
/// apply to the type.
bool set_state_word(const ObjectType& type, ObjectState* state, const std::string& word);

/// The state words that contradict `word` ("open" ↔ "closed", "filled_water" ↔ "empty" and
/// "filled_coffee", ...).
bool state_words_conflict(const std::string& a, const std::string& b);

/// The text of one state word in an observation: "open", "turned on", "filled with water",
/// "not sliced", "cooked" ("toasted" is not used: ai2thor reports isCooked).
std::string state_phrase(const std::string& word);

/// One object instance.
struct Object {
  std::string id;  // unique, e.g. "StoveBurner-4", "Pot", "BreadSliced"
  const ObjectType* type = nullptr;
  ObjectState state;
  std::string area;    // fixed objects: where they stand ("sink", "stove", ...);
                       // dropped objects: where they fell
  std::string parent;  // the receptacle it is in/on ("" for fixed or held objects)
  Relation parent_relation = Relation::kOnTop;  // kInside or kOnTop
};

/// A spatial relation that holds between two resting objects (on the left of, ...).
struct SpatialEdge {
  std::string a;
  Relation relation = Relation::kBeside;
  std::string b;
};

/// One edge of the scene graph: `source relation target`, with "RobotGripper" as the node of
/// the gripper (inside it = held).
struct GraphEdge {
  std::string source;
  Relation relation = Relation::kInside;
  std::string target;
  bool derived = false;  // implied by nesting (potato on plate, plate inside microwave →
                         // potato inside microwave), as ai2thor's parentReceptacles lists it
  bool operator==(const GraphEdge& o) const {
    return source == o.source && relation == o.relation && target == o.target;
  }
};

/// The id of the gripper node in scene graphs.
extern const char* const kGripperId;
/// The id of the floor, present in every scene (dropped objects land on it).
extern const char* const kFloorId;

/// The world: objects with states, support relations, spatial relations, the robot's area and
/// its gripper (at most one object).
class Scene {
 public:
  /// Adds an object; throws UserError (prefixed with `where`) on a duplicate id, an unknown type
  /// or a display name that another object already has.
  void add_object(Object object, const std::string& where);

  Object* find(const std::string& id);
  const Object* find(const std::string& id) const;
  const std::vector<Object>& objects() const { return objects_; }

  /// The object an action argument names: the object with that id, else the first object of
  /// that type (preferring one in the robot's area); "" when none.
  std::string resolve(const std::string& arg) const;

  /// Objects directly in or on `id`, in insertion order.
  std::vector<std::string> children(const std::string& id) const;

  /// The area an object is in (a held object is where the robot is).
  std::string area_of(const std::string& id) const;

  /// Whether the robot can reach `id` now: same area and not shut inside a closed receptacle.
  bool reachable(const std::string& id) const;

  /// Whether some enclosing openable receptacle of `id` is closed.
  bool enclosed(const std::string& id) const;

  /// The held object or "".
  const std::string& held() const { return held_; }
  const std::string& robot_area() const { return robot_area_; }
  const std::string& robot_at() const { return robot_at_; }

  void set_robot(const std::string& area, const std::string& at) {
    robot_area_ = area;
    robot_at_ = at;
  }

  /// Moves `id` into the gripper (removing its support and spatial edges).
  void hold(const std::string& id);
  /// Puts `id` (held or not) in/on `receptacle` (removing its spatial edges).
  void place(const std::string& id, const std::string& receptacle, Relation relation);
  /// Drops the held object onto the floor in the robot's area.
  void drop_held();

  void add_spatial(const SpatialEdge& edge) { spatial_.push_back(edge); }
  const std::vector<SpatialEdge>& spatial() const { return spatial_; }

  /// The scene graph's edges: support edges (direct and derived nesting), the gripper edge and
  /// the spatial edges, in a fixed order.
  std::vector<GraphEdge> edges() const;

  /// Whether the ancestor chain of `id` contains `ancestor`.
  bool nested_in(const std::string& id, const std::string& ancestor) const;

  /// The scene graph as JSON: {"nodes": [{id, name, type, states}], "edges": [{source,
  /// relation, target}]} (the episode format of `cohex datagen --episodes`).
  Json to_json() const;

 private:
  void remove_spatial(const std::string& id);

  std::vector<Object> objects_;
  std::vector<SpatialEdge> spatial_;
  std::string held_;
  std::string robot_area_;
  std::string robot_at_;
};

}  // namespace cohex::rules
