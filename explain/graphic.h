#pragma once
// The graphical explanation E^g = E^π ∪ E^{O_j} of a step j (paper Sec. III-A):
// E^π is the plan up to step j, E^{O_j} the scene sub-graph that the paper's filter keeps —
// the vertices that are arguments of the action at j (with what the gripper carried into the
// step and what it holds after it) plus every vertex with an edge to one of them, and every
// edge between two vertices kept (so also one between two neighbours, which the paper's
// filter leaves out). The filter and the sentences are datagen's (the same code that
// rendered the training data), applied to the episode's scene-graph JSON; only the random
// caps, inverse readings and shuffling of the generator are left out, so that the explanation
// is deterministic and complete.

#include <set>
#include <string>
#include <vector>

#include "explain/episode.h"

namespace cohex::explain {

/// The filtered scene sub-graph E^{O_j} of one step.
struct SubGraph {
  int step = -1;
  std::vector<std::string> arguments;   // the action's arguments, what the gripper carried into
                                        // the step and what it holds after it (node ids)
  std::vector<std::string> nodes;       // the vertices shown: the gripper, then the others in
                                        // the graph's node order
  std::vector<rules::GraphEdge> edges;  // the edges between shown vertices (the gripper edge
                                        // included when the gripper holds an object)
  std::string held;                     // the object in the gripper after the step, or ""
  std::vector<std::string> sentences;   // the observation as the authors' sentences
};

/// E^{O_j}: the filter applied to the scene graph after step `step` (any observed step).
SubGraph observation_subgraph(const Episode& episode, int step);

/// E^π_j as the paper's plan premise: "To <task type>, robot has this plan - <steps 0..j>."
std::string plan_premise(const Episode& episode, int step);

/// E^{O_j} as the paper's observation premise: "Robot attempts to <action at j>. Robot sees
/// <sentences>."
std::string observation_premise(const Episode& episode, int step);

/// The key frames (paper Sec. III-C): the executed steps j whose scene graph differs from the
/// one before (O_{j-1}; the initial graph for j = 0). Steps that change nothing a graph shows
/// (navigation) are not key frames. Ascending.
std::vector<int> key_frames(const Episode& episode);

/// The refinement template of the paper (Sec. III-C) for step `step`: "The robot failed to
/// complete [TASK] because it was unable to perform [ACTION] at [TIME]", with the task name,
/// the step's plan text and its time (generator::refinement_template).
std::string template_text(const Episode& episode, int step);

}  // namespace cohex::explain
