#pragma once
// Plan and scene variants from the world model: each task variant of the library
// becomes many, by renumbering the instances of a type (the pot goes on the second burner
// instead of the fourth, the potato lies on the first countertop instead of the third), by
// substituting an interchangeable object type (a kettle for the pot, a cup for the mug, a side
// table for the dining table) and by reordering two adjacent independent steps of the plan
// (turning off the faucet after picking up the pot) and by an optional waypoint on the way to a
// navigation target (moving to the dining table before moving to the sink). Every variant is run in
// the simulator and kept only when its plan still reaches its (renamed) goal.

#include <string>
#include <vector>

#include "generator/task_library.h"

namespace cohex::generator {

/// Which expansions apply and how many variants a task may get.
struct VariantExpansion {
  bool renumber_instances = true;   // swap the ids of two instances of a numbered type
  bool substitute_types = true;     // replace a plan object by an interchangeable type
  bool reorder_steps = true;        // swap two adjacent steps that share no object
  bool insert_waypoints = true;     // an optional step: the robot first moves to a fixed object
                                    // the plan does not use (a countertop, the fridge) on its way
  int max_variants_per_task = 256;  // cap (the library's own variants always come first)
};

/// The sets of ai2thor types the expansion may substitute for one another.
const std::vector<std::vector<std::string>>& interchangeable_types();

/// `variant` with object ids renamed by `rename` (an object's type follows its new id) in its
/// scene, plan and goal; bare type arguments of the plan follow `rename` too.
TaskVariant rename_variant(const TaskVariant& variant,
                           const std::vector<std::pair<std::string, std::string>>& rename,
                           const std::string& where);

/// The task's variants followed by their expansions, each with an id that says how it was made
/// ("burner-4~StoveBurner-4=StoveBurner-2~swap-5"), in a fixed order independent of any seed;
/// at most options.max_variants_per_task in all.
std::vector<TaskVariant> expand_variants(const TaskSpec& task, const VariantExpansion& options);

}  // namespace cohex::generator
