#pragma once
// The explanation as a figure (issue 9, item 5): explanation.svg shows the plan as a timeline
// with the failure step (and the step whose graphic is shown) marked, the scene sub-graph
// E^{O_j} of that step — objects with their states as boxes, relations as labelled edges, laid
// out in layers by support (what rests on or in something is drawn above it) so that no two
// boxes overlap — and the final text beneath, wrapped. explanation.html puts the figure beside
// the textual explanation and every classification, self-contained (inline SVG and CSS).

#include <string>
#include <vector>

#include "explain/episode.h"
#include "explain/graphic.h"
#include "explain/refine.h"

namespace cohex::explain {

/// A box of the sub-graph layout (pixels, top-left origin).
struct NodeBox {
  std::string id;
  double x = 0, y = 0, w = 0, h = 0;
  int level = 0;  // support layer: 0 = rests on nothing shown
};

/// Lays out the sub-graph's nodes in support layers, left to right within a layer, with at
/// least `gap` pixels between boxes. Exposed so that tests can check for overlaps.
std::vector<NodeBox> layout_subgraph(const SceneGraph& graph, const SubGraph& sub, double gap = 40);

/// Whether two boxes overlap (touching edges do not count).
bool boxes_overlap(const NodeBox& a, const NodeBox& b);

/// Words of `text` greedily wrapped to lines of at most `max_chars` characters (UTF-8 code
/// points; a longer word gets a line of its own).
std::vector<std::string> wrap_text(const std::string& text, int max_chars);

/// The standalone SVG figure of a result.
std::string explanation_svg(const Episode& episode, const ExplanationResult& result);

/// The self-contained HTML page: the figure beside the textual explanation and the table of
/// classifications.
std::string explanation_html(const Episode& episode, const ExplanationResult& result);

}  // namespace cohex::explain
