#pragma once
// Episodes as `cohex datagen --episodes` writes them: the task, the whole
// plan, the failure step i, the scene graph O_j after every executed step (nodes with states,
// edges with relations) and the textual explanation E^t. Reading validates every field the
// explanation needs and names the file, the episode and the field on error (UserError).

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "core/labels.h"
#include "rules/world.h"

namespace cohex::explain {

/// One vertex of a scene graph.
struct GraphNode {
  std::string id;                   // unique, e.g. "StoveBurner-4", "RobotGripper"
  std::string name;                 // display name, e.g. "fourth stove burner"
  std::string type;                 // ai2thor type, e.g. "StoveBurner"
  std::vector<std::string> states;  // state phrases, e.g. {"filled with water", "clean"}
};

/// A scene graph O_j.
struct SceneGraph {
  std::vector<GraphNode> nodes;
  std::vector<rules::GraphEdge> edges;  // source relation target; "X inside RobotGripper" =
                                        // held

  /// The node with that id, or nullptr.
  const GraphNode* find(const std::string& id) const;
  /// The object inside the gripper, or "".
  std::string held() const;
  bool operator==(const SceneGraph& o) const;
  bool operator!=(const SceneGraph& o) const { return !(*this == o); }
};

/// One plan step.
struct PlanStep {
  std::string action;                  // REFLECT's form as written: "(put_on, Mug, SinkBasin)"
  std::string text;                    // plan text: "put mug on sink"
  std::string time;                    // when it began: "00:24" (may be empty)
  bool executed = false;               // the run reached it
  bool ok = true;                      // executed and succeeded
  std::string reason;                  // why it failed (failed steps)
  std::vector<std::string> arguments;  // its objects resolved to graph node ids (executed steps)
};

/// The ground truth of an episode's explanations, where the episode carries it (generated
/// episodes: the generator's labels, "expected"). The text's verdict composes its plan and scene
/// parts by the paper's rule; the template's is the generator's verdict on its claim, failed(A)
/// of the failed step, against the graphic at the failure step.
struct ExpectedVerdicts {
  Coherence text = Coherence::kN;           // the given explanation E^t, the whole graphic
  Coherence plan = Coherence::kN;           // E^t against the plan part E^π
  Coherence scene = Coherence::kN;          // E^t against the scene part E^O
  Coherence template_text = Coherence::kN;  // the paper's template against the whole graphic
};

/// One episode.
struct Episode {
  std::string source;             // "FILE: episode K", for messages
  std::string task_id;            // may be empty
  std::string task;               // task name, e.g. "boil water" ([TASK] of the template)
  std::string task_type;          // e.g. "boilWater" (may be empty)
  std::vector<PlanStep> plan;     // the whole plan
  int failure_step = -1;          // i: the first failed step
  int explained_step = -1;        // the step the generator's explanation is about (-1 if
                                  // absent)
  SceneGraph initial;             // O_0 before the first step (empty when absent)
  std::vector<SceneGraph> after;  // after[j] = the scene graph after step j, j = 0..i
  std::string explanation;        // E^t
  std::string failure_type;       // generator family (informative only)
  std::string variant;            // "e" / "c" (informative only)
  std::optional<ExpectedVerdicts> expected;  // ground truth, when the episode carries it
};

/// Parses one episode object; `where` prefixes errors ("FILE: episode K").
Episode parse_episode(const Json& doc, const std::string& where);

/// Reads FILE (one episode object or an array of them) and returns episode `index` (0-based).
/// UserError naming the file, the episode and the field when anything is missing or wrong, or
/// when the index is out of range.
Episode read_episode(const std::filesystem::path& path, int index);

/// Number of episodes in FILE (1 for a single object).
int count_episodes(const std::filesystem::path& path);

}  // namespace cohex::explain
