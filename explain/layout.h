#pragma once
// The geometry of the scene sub-graph figure: boxes in
// support layers (what rests on or in something is drawn above it) and edges routed so that
// none passes through a box it does not join, no two share an end point, and every label sits
// on its own edge without covering a box or another label. render.cpp only draws what this
// computes, so that the tests can check the picture on these numbers.

#include <string>
#include <vector>

#include "explain/episode.h"
#include "explain/graphic.h"

namespace cohex::explain {

/// A point of the figure (pixels, top-left origin, y down).
struct Point {
  double x = 0, y = 0;
};

/// A box of the sub-graph layout (pixels, top-left origin).
struct NodeBox {
  std::string id;
  double x = 0, y = 0, w = 0, h = 0;
  int level = 0;                   // support layer: 0 = rests on nothing shown
  std::string name;                // the object's display name (bold first line)
  std::vector<std::string> lines;  // its states and contents, one per line, as drawn
  bool argument = false;           // an argument of the action (or what the gripper carried)
  bool gripper = false;            // the robot gripper
};

/// One drawn edge: its route and its label.
struct EdgeRoute {
  rules::GraphEdge edge;
  bool support = false;     // inside / on top of (solid, drawn downwards); else spatial (dashed)
  bool curved = false;      // a quadratic arc over a row (path holds its samples)
  std::vector<Point> path;  // from the source to the target; the arrow head is at the end
  std::string label;        // "inside", "left of", ...
  double lx = 0, ly = 0, lw = 0, lh = 0;  // the label's box, centred on a point of `path`
};

/// The whole sub-graph, shifted so that everything drawn lies in [0, width] x [0, height].
struct SceneLayout {
  std::vector<NodeBox> boxes;
  std::vector<EdgeRoute> edges;
  int hidden = 0;  // support edges implied by nesting, not drawn (X on Y, Y in Z: X in Z)
  double width = 0, height = 0;
};

/// Lays out the sub-graph's nodes in support layers, left to right within a layer, with at
/// least `gap` pixels between boxes. Exposed so that tests can check for overlaps.
std::vector<NodeBox> layout_subgraph(const SceneGraph& graph, const SubGraph& sub, double gap = 40);

/// The boxes of layout_subgraph with every edge routed and labelled.
SceneLayout layout_scene(const SceneGraph& graph, const SubGraph& sub);

/// Whether two boxes overlap (touching edges do not count).
bool boxes_overlap(const NodeBox& a, const NodeBox& b);

/// Whether the segment a-b passes through the inside of the box shrunk by `inset` pixels.
bool segment_crosses_box(Point a, Point b, const NodeBox& box, double inset = 1);

/// Words of `text` greedily wrapped to lines of at most `max_chars` characters (UTF-8 code
/// points; a longer word gets a line of its own).
std::vector<std::string> wrap_text(const std::string& text, int max_chars);

/// Number of UTF-8 code points of `s`.
size_t utf8_length(const std::string& s);

/// A conservative width estimate of `s` at `size` px in DejaVu Sans, the font Debian's
/// Chromium falls back to (about 0.6 em per character on average; bold a little more).
double text_width(const std::string& s, double size, bool bold = false);

/// The lines a box shows under the object's name: its states, with "empty" said as what it
/// means ("no liquid": the fill state), and what lies inside it in the whole graph ("holds
/// apple slice"), so that a bowl with slices in it does not read as empty.
std::vector<std::string> box_lines(const SceneGraph& graph,
                                   const std::string& id,
                                   const SubGraph& sub);

}  // namespace cohex::explain
