#include "explain/layout.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <tuple>

namespace cohex::explain {

namespace {

constexpr double kLevelGap = 70;     // vertical room between layers (edge labels, channels)
constexpr double kLabelHeight = 15;  // an edge label's box
constexpr double kChannelStep = 7;   // between two routes that share a channel
constexpr int kContentsShown = 3;    // names listed in "holds ..." before "and K more"
constexpr int kLineChars = 24;       // a box's state lines wrap here

bool is_support(rules::Relation r) {
  return r == rules::Relation::kInside || r == rules::Relation::kOnTop;
}

std::string relation_label(rules::Relation r) {
  switch (r) {
    case rules::Relation::kInside:
      return "inside";
    case rules::Relation::kOnTop:
      return "on top of";
    case rules::Relation::kLeftOf:
      return "left of";
    case rules::Relation::kRightOf:
      return "right of";
    case rules::Relation::kBeside:
      return "beside";
  }
  return "";
}

std::string node_name(const SceneGraph& g, const std::string& id) {
  const GraphNode* n = g.find(id);
  return n ? n->name : id;
}

// The support edges drawn: in/on edges between shown nodes, without those implied by nesting
// (X on Y, Y in Z makes "X in Z" redundant in a picture that shows both).
std::vector<rules::GraphEdge> drawn_support(const SubGraph& sub, int* hidden) {
  std::vector<rules::GraphEdge> sup;
  for (const auto& e : sub.edges) {
    if (is_support(e.relation)) sup.push_back(e);
  }
  std::vector<rules::GraphEdge> out;
  for (const auto& e : sup) {
    bool implied = false;
    for (const auto& a : sup) {
      if (a.source != e.source || a.target == e.target) continue;
      for (const auto& b : sup) implied = implied || (b.source == a.target && b.target == e.target);
    }
    if (implied) {
      ++*hidden;
    } else {
      out.push_back(e);
    }
  }
  return out;
}

struct Box {
  double x, y, w, h;
  bool overlaps(const Box& o) const {
    return x < o.x + o.w && o.x < x + w && y < o.y + o.h && o.y < y + h;
  }
};

Box box_of(const NodeBox& b) { return {b.x, b.y, b.w, b.h}; }

double path_length(const std::vector<Point>& p) {
  double len = 0;
  for (size_t k = 1; k < p.size(); ++k) len += std::hypot(p[k].x - p[k - 1].x, p[k].y - p[k - 1].y);
  return len;
}

// The point at `f` (0..1) of the path's length.
Point point_along(const std::vector<Point>& p, double f) {
  double want = path_length(p) * f;
  for (size_t k = 1; k < p.size(); ++k) {
    double seg = std::hypot(p[k].x - p[k - 1].x, p[k].y - p[k - 1].y);
    if (seg > 0 && want <= seg) {
      double t = want / seg;
      return {p[k - 1].x + (p[k].x - p[k - 1].x) * t, p[k - 1].y + (p[k].y - p[k - 1].y) * t};
    }
    want -= seg;
  }
  return p.back();
}

// The label's box on `path`: at the first point along it (the middle first, then outwards)
// where it covers nothing in `taken`, else where it covers the least; with the area covered.
std::pair<Box, double> place_label(const std::vector<Point>& path,
                                   double w,
                                   double h,
                                   const std::vector<Box>& taken) {
  Box best{};
  double least = std::numeric_limits<double>::max();
  for (int step = 0; step <= 18; ++step) {
    // 0.5, 0.45, 0.55, 0.4, 0.6, ... 0.05, 0.95
    double f = 0.5 + (step % 2 ? -1 : 1) * 0.05 * ((step + 1) / 2);
    Point c = point_along(path, f);
    Box cand{c.x - w / 2, c.y - h / 2, w, h};
    double covered = 0;
    for (const auto& t : taken) {
      if (!cand.overlaps(t)) continue;
      covered += (std::min(cand.x + cand.w, t.x + t.w) - std::max(cand.x, t.x)) *
                 (std::min(cand.y + cand.h, t.y + t.h) - std::max(cand.y, t.y));
    }
    if (covered < least) {
      least = covered;
      best = cand;
    }
    if (covered == 0) break;
  }
  return {best, least};
}

// Where an edge leaves or enters a box: the side, and the other end's centre, by which the
// ends on one side are ordered so that their routes do not cross next to the box.
enum class Side { kTop, kBottom };

struct Attachment {
  size_t box;
  Side side;
  double key;   // the other end's centre x
  size_t edge;  // index into the routes
  bool source;  // the edge's source end (else its target end)
};

}  // namespace

size_t utf8_length(const std::string& s) {
  size_t n = 0;
  for (unsigned char c : s) n += (c & 0xC0) != 0x80;
  return n;
}

double text_width(const std::string& s, double size, bool bold) {
  return static_cast<double>(utf8_length(s)) * size * (bold ? 0.66 : 0.6);
}

bool boxes_overlap(const NodeBox& a, const NodeBox& b) { return box_of(a).overlaps(box_of(b)); }

bool segment_crosses_box(Point a, Point b, const NodeBox& box, double inset) {
  // Liang-Barsky clipping of the segment against the shrunk box.
  const double x0 = box.x + inset, x1 = box.x + box.w - inset;
  const double y0 = box.y + inset, y1 = box.y + box.h - inset;
  if (x0 >= x1 || y0 >= y1) return false;
  double t0 = 0, t1 = 1;
  const double dx = b.x - a.x, dy = b.y - a.y;
  for (auto [p, q] : {std::pair(-dx, a.x - x0), std::pair(dx, x1 - a.x), std::pair(-dy, a.y - y0),
                      std::pair(dy, y1 - a.y)}) {
    if (p == 0) {
      if (q < 0) return false;
      continue;
    }
    double t = q / p;
    if (p < 0) {
      t0 = std::max(t0, t);
    } else {
      t1 = std::min(t1, t);
    }
    if (t0 > t1) return false;
  }
  return t1 - t0 > 1e-9;
}

std::vector<std::string> wrap_text(const std::string& text, int max_chars) {
  std::vector<std::string> lines;
  std::string line;
  size_t start = 0;
  while (start < text.size()) {
    size_t end = text.find(' ', start);
    if (end == std::string::npos) end = text.size();
    std::string word = text.substr(start, end - start);
    start = end + 1;
    if (word.empty()) continue;
    if (!line.empty() && static_cast<int>(utf8_length(line) + 1 + utf8_length(word)) > max_chars) {
      lines.push_back(line);
      line.clear();
    }
    line += (line.empty() ? "" : " ") + word;
  }
  if (!line.empty()) lines.push_back(line);
  return lines;
}

std::vector<std::string> box_lines(const SceneGraph& g,
                                   const std::string& id,
                                   const SubGraph& sub) {
  if (id == rules::kGripperId) {
    return sub.held.empty() ? std::vector<std::string>{"holds nothing"}
                            : std::vector<std::string>{};
  }
  const GraphNode* n = g.find(id);
  if (!n) return {};
  std::vector<std::string> lines;
  // The simulator's "empty" is the fill state (rules::Fill): no water or coffee in it.
  for (const auto& s : n->states) lines.push_back(s == "empty" ? "no liquid" : s);
  std::vector<std::string> inside;
  for (const auto& e : g.edges) {
    if (e.target == id && e.relation == rules::Relation::kInside) {
      inside.push_back(node_name(g, e.source));
    }
  }
  if (!inside.empty()) {
    std::string held = "holds ";
    for (size_t k = 0; k < inside.size() && k < kContentsShown; ++k) {
      held += (k == 0 ? "" : k + 1 == inside.size() ? " and " : ", ") + inside[k];
    }
    if (inside.size() > kContentsShown) {
      held += " and " + std::to_string(inside.size() - kContentsShown) + " more";
    }
    for (auto& l : wrap_text(held, kLineChars)) lines.push_back(l);
  }
  return lines;
}

namespace {

// Longest-path layering: what rests on or in something sits one layer above it.
std::map<std::string, int> support_levels(const SubGraph& sub,
                                          const std::vector<rules::GraphEdge>& sup) {
  std::map<std::string, int> level;
  for (const auto& id : sub.nodes) level[id] = 0;
  for (size_t pass = 0; pass < sub.nodes.size(); ++pass) {
    for (const auto& e : sup) {
      if (level.count(e.source) && level.count(e.target)) {
        level[e.source] = std::max(level[e.source], level[e.target] + 1);
      }
    }
  }
  return level;
}

// A vertex that only a spatial edge links to the rest (a tomato left of the bread, whose own
// support the filter left out) goes into its partner's layer, beside it, so that the edge
// is a short horizontal line rather than a diagonal across other edges. Returns each such
// vertex's partner and moves it into the partner's layer in `level`.
std::map<std::string, std::string> spatial_partners(const SubGraph& sub,
                                                    const std::vector<rules::GraphEdge>& sup,
                                                    std::map<std::string, int>* level) {
  std::map<std::string, std::string> partner;
  auto in_support = [&](const std::string& id) {
    for (const auto& e : sup) {
      if (e.source == id || e.target == id) return true;
    }
    return false;
  };
  for (const auto& e : sub.edges) {
    if (is_support(e.relation) || !level->count(e.source) || !level->count(e.target)) continue;
    for (const auto& [x, y] : {std::pair(e.source, e.target), std::pair(e.target, e.source)}) {
      if (!in_support(x) && in_support(y) && !partner.count(x)) {
        partner[x] = y;
        (*level)[x] = (*level)[y];
      }
    }
  }
  return partner;
}

// The box of `id` in layer `level`, sized to its name and lines (not yet placed).
NodeBox sized_box(const SceneGraph& g, const SubGraph& sub, const std::string& id, int level) {
  NodeBox b;
  b.id = id;
  b.level = level;
  b.name = node_name(g, id);
  b.lines = box_lines(g, id, sub);
  b.gripper = id == rules::kGripperId;
  b.argument = std::find(sub.arguments.begin(), sub.arguments.end(), id) != sub.arguments.end();
  double w = text_width(b.name, 13, true);
  for (const auto& s : b.lines) w = std::max(w, text_width(s, 11));
  b.w = std::max(90.0, w + 20);
  b.h = 26 + 14.0 * static_cast<double>(b.lines.size());
  return b;
}

// The room a spatial edge between `a` and `b` needs for its label (0 when none joins them).
double spatial_gap(const SubGraph& sub, const std::string& a, const std::string& b) {
  for (const auto& e : sub.edges) {
    if (is_support(e.relation)) continue;
    if ((e.source == a && e.target == b) || (e.source == b && e.target == a)) {
      return text_width(relation_label(e.relation), 11) + 24;
    }
  }
  return 0;
}

// The top of each layer's row: rows from the top (highest layer) down, each as tall as its
// tallest box.
std::vector<double> row_tops(const SubGraph& sub,
                             std::map<std::string, NodeBox>& boxes,
                             int max_level) {
  std::vector<double> row_y(static_cast<size_t>(max_level) + 1, 0);
  double y = 0;
  for (int l = max_level; l >= 0; --l) {
    row_y[static_cast<size_t>(l)] = y;
    double h = 0;
    for (const auto& id : sub.nodes) {
      if (boxes[id].level == l) h = std::max(h, boxes[id].h);
    }
    y += h + kLevelGap;
  }
  return row_y;
}

// The boxes of layer `l` in drawing order, each with the x its centre wants. Layer 0 as the
// graph lists it; higher layers by the position of what they rest on (the boxes `placed` in
// the layers below), so that edges stay short and do not cross; a spatial partner right after
// its partner.
std::vector<std::pair<double, std::string>> row_order(
    int l,
    const SubGraph& sub,
    std::map<std::string, NodeBox>& boxes,
    const std::vector<rules::GraphEdge>& sup,
    const std::vector<NodeBox>& placed,
    const std::map<std::string, std::string>& partner) {
  std::vector<std::pair<double, std::string>> row;
  double next = 0;
  for (const auto& id : sub.nodes) {
    if (boxes[id].level != l) continue;
    double want = next, n = 0, sum = 0;
    for (const auto& e : sup) {
      if (e.source != id) continue;
      for (const auto& below : placed) {
        if (below.id == e.target) {
          sum += below.x + below.w / 2;
          ++n;
        }
      }
    }
    if (n > 0) want = sum / n;
    row.push_back({want, id});
    next += 1;
  }
  for (auto& [want, id] : row) {
    auto it = partner.find(id);
    if (it == partner.end()) continue;
    for (const auto& [w, other] : row) {
      if (other == it->second) want = w + 1e-3;  // right after its partner
    }
  }
  if (l > 0) {
    std::stable_sort(row.begin(), row.end(),
                     [](const auto& a, const auto& b) { return a.first < b.first; });
  }
  return row;
}

}  // namespace

std::vector<NodeBox> layout_subgraph(const SceneGraph& g, const SubGraph& sub, double gap) {
  int hidden = 0;
  const std::vector<rules::GraphEdge> sup = drawn_support(sub, &hidden);
  std::map<std::string, int> level = support_levels(sub, sup);
  const std::map<std::string, std::string> partner = spatial_partners(sub, sup, &level);
  std::map<std::string, NodeBox> boxes;
  int max_level = 0;
  for (const auto& id : sub.nodes) {
    boxes[id] = sized_box(g, sub, id, level[id]);
    max_level = std::max(max_level, level[id]);
  }
  const std::vector<double> row_y = row_tops(sub, boxes, max_level);
  std::vector<NodeBox> out;
  for (int l = 0; l <= max_level; ++l) {
    double right = -1e9;
    std::string prev;
    for (const auto& [want, id] : row_order(l, sub, boxes, sup, out, partner)) {
      NodeBox b = boxes[id];
      double g_min = prev.empty() ? 0 : std::max(gap, spatial_gap(sub, prev, id));
      double x = l == 0 ? (prev.empty() ? 0 : right + g_min) : want - b.w / 2;
      if (!prev.empty()) x = std::max(x, right + g_min);
      b.x = x;
      b.y = row_y[static_cast<size_t>(l)];
      right = b.x + b.w;
      prev = id;
      out.push_back(b);
    }
  }
  double min_x = 0;
  for (const auto& b : out) min_x = std::min(min_x, b.x);
  for (auto& b : out) b.x -= min_x;
  return out;
}

namespace {

// One way an edge may go, and the channel it takes ({0, -1} for none).
struct RouteCandidate {
  std::vector<Point> path;
  std::pair<int, int> channel{0, -1};
};

// Routes and labels the edges of a layout whose boxes are placed: each end gets its own point
// on its box's side, and each edge in turn takes the first of its candidate routes that passes
// through no other box and has a free spot for its label; failing that, the one with the
// fewest crossings and the least label overlap.
class EdgeRouter {
 public:
  explicit EdgeRouter(SceneLayout* layout) : out_(*layout), boxes_(layout->boxes) {
    for (size_t k = 0; k < boxes_.size(); ++k) {
      const NodeBox& b = boxes_[k];
      at_[b.id] = k;
      row_bottom_[b.level] = std::max(row_bottom_[b.level], b.y + b.h);
      taken_.push_back(box_of(b));
    }
  }

  // The support edges drawn (counting those implied by nesting in out_.hidden), then the
  // spatial ones, each between two shown boxes.
  void collect_edges(const SubGraph& sub) {
    for (const auto& e : drawn_support(sub, &out_.hidden)) {
      if (at_.count(e.source) && at_.count(e.target)) {
        out_.edges.push_back({e, true, false, {}, relation_label(e.relation)});
      }
    }
    for (const auto& e : sub.edges) {
      if (!is_support(e.relation) && at_.count(e.source) && at_.count(e.target)) {
        out_.edges.push_back({e, false, false, {}, relation_label(e.relation)});
      }
    }
  }

  // Every end on a box's top or bottom side gets its own point, so that two routes never merge
  // into one line at a box (two nearly parallel arrows would read as one). Edges between
  // same-row boxes with a box between them become arcs over the row.
  void assign_ports() {
    std::vector<Attachment> ends;
    for (size_t k = 0; k < out_.edges.size(); ++k) {
      size_t s = at_[out_.edges[k].edge.source], t = at_[out_.edges[k].edge.target];
      if (boxes_[s].y != boxes_[t].y) {
        bool s_up = boxes_[s].y < boxes_[t].y;
        ends.push_back({s, s_up ? Side::kBottom : Side::kTop, centre(t), k, true});
        ends.push_back({t, s_up ? Side::kTop : Side::kBottom, centre(s), k, false});
      } else if (!adjacent(s, t)) {
        out_.edges[k].curved = true;
        ends.push_back({s, Side::kTop, centre(t), k, true});
        ends.push_back({t, Side::kTop, centre(s), k, false});
      }
    }
    std::map<std::pair<size_t, Side>, std::vector<const Attachment*>> by_side;
    for (const auto& a : ends) by_side[{a.box, a.side}].push_back(&a);
    for (auto& [key, list] : by_side) {
      std::stable_sort(list.begin(), list.end(),
                       [](const Attachment* a, const Attachment* b) { return a->key < b->key; });
      const NodeBox& b = boxes_[key.first];
      for (size_t k = 0; k < list.size(); ++k) {
        double x = b.x + b.w * static_cast<double>(k + 1) / static_cast<double>(list.size() + 1);
        port_[{list[k]->edge, list[k]->source}] = {x, key.second == Side::kTop ? b.y : b.y + b.h};
      }
    }
  }

  void route_all() {
    for (size_t k = 0; k < out_.edges.size(); ++k) route(k);
  }

 private:
  double centre(size_t b) const { return boxes_[b].x + boxes_[b].w / 2; }

  // Same-row neighbours with nothing between them are joined side to side.
  bool adjacent(size_t a, size_t b) const {
    double l = std::min(boxes_[a].x, boxes_[b].x), r = std::max(boxes_[a].x, boxes_[b].x);
    for (const auto& o : boxes_) {
      if (o.level == boxes_[a].level && o.x > l && o.x < r) return false;
    }
    return true;
  }

  int crossings(const std::vector<Point>& p, size_t s, size_t t) const {
    int n = 0;
    for (size_t b = 0; b < boxes_.size(); ++b) {
      if (b == s || b == t) continue;
      for (size_t k = 1; k < p.size(); ++k) n += segment_crosses_box(p[k - 1], p[k], boxes_[b]);
    }
    return n;
  }

  // Between rows: straight if nothing is in the way, else down into the free channel under the
  // upper row or over the lower one, across, and down again.
  std::vector<RouteCandidate> layered_routes(size_t k, const NodeBox& a, const NodeBox& b) {
    Point p = port_[{k, true}], q = port_[{k, false}];
    const NodeBox& up = a.y < b.y ? a : b;
    const NodeBox& low = a.y < b.y ? b : a;
    std::vector<RouteCandidate> tries;
    tries.push_back({{p, q}});
    for (const auto& [level, below] : {std::pair(up.level, 1), std::pair(low.level, 0)}) {
      int used = channel_use_[{level, below}];
      double cy =
          below ? row_bottom_[level] + 16 + kChannelStep * used : low.y - 16 - kChannelStep * used;
      tries.push_back({{p, {p.x, cy}, {q.x, cy}, q}, {level, below}});
    }
    return tries;
  }

  // Over the row, higher when lower arcs leave no room for the label.
  std::vector<RouteCandidate> arc_routes(size_t k) {
    Point p = port_[{k, true}], q = port_[{k, false}];
    std::vector<RouteCandidate> tries;
    double first = 34 + 12.0 * (arcs_++ % 3);
    for (double lift = first; lift < first + 60; lift += 14) {
      Point c{(p.x + q.x) / 2, std::min(p.y, q.y) - 2 * lift};
      std::vector<Point> arc;
      for (int i = 0; i <= 16; ++i) {
        double u = i / 16.0, v = 1 - u;
        arc.push_back({v * v * p.x + 2 * u * v * c.x + u * u * q.x,
                       v * v * p.y + 2 * u * v * c.y + u * u * q.y});
      }
      tries.push_back({arc});
    }
    return tries;
  }

  // Side to side between same-row neighbours; a second route between the same pair is offset
  // from the first.
  RouteCandidate side_route(size_t s, size_t t) {
    const NodeBox& a = boxes_[s];
    const NodeBox& b = boxes_[t];
    bool a_left = a.x < b.x;
    const NodeBox& l = a_left ? a : b;
    const NodeBox& rt = a_left ? b : a;
    int n = side_pairs_[{std::min(s, t), std::max(s, t)}]++;
    double y = l.y + std::min(l.h, rt.h) / 2 + (n % 2 ? 1 : -1) * ((n + 1) / 2) * 10.0;
    return {{{a_left ? a.x + a.w : a.x, y}, {a_left ? b.x : b.x + b.w, y}}};
  }

  void route(size_t k) {
    EdgeRoute& r = out_.edges[k];
    r.lw = text_width(r.label, 11) + 8;
    r.lh = kLabelHeight;
    size_t s = at_[r.edge.source], t = at_[r.edge.target];
    std::vector<RouteCandidate> tries = boxes_[s].y != boxes_[t].y
                                            ? layered_routes(k, boxes_[s], boxes_[t])
                                        : r.curved ? arc_routes(k)
                                                   : std::vector<RouteCandidate>{side_route(s, t)};
    size_t best = 0;
    Box best_label{};
    std::pair<int, double> least{std::numeric_limits<int>::max(), 0};
    for (size_t c = 0; c < tries.size(); ++c) {
      auto [label, covered] = place_label(tries[c].path, r.lw, r.lh, taken_);
      std::pair<int, double> cost{crossings(tries[c].path, s, t), covered};
      if (cost < least) {
        least = cost;
        best = c;
        best_label = label;
      }
      if (cost.first == 0 && cost.second == 0) break;
    }
    if (tries[best].channel.second >= 0) ++channel_use_[tries[best].channel];
    r.path = tries[best].path;
    r.lx = best_label.x;
    r.ly = best_label.y;
    taken_.push_back(best_label);
  }

  SceneLayout& out_;
  const std::vector<NodeBox>& boxes_;
  std::map<std::string, size_t> at_;
  std::map<int, double> row_bottom_;
  std::map<std::pair<size_t, bool>, Point> port_;        // (edge, source end) -> point
  std::map<std::pair<size_t, size_t>, int> side_pairs_;  // side-to-side routes per pair so far
  std::map<std::pair<int, int>, int> channel_use_;       // (level, below=1/above=0) -> routes
  std::vector<Box> taken_;                               // boxes and labels placed so far
  int arcs_ = 0;
};

// Shifts everything into [0, width] x [0, height]: arcs and their labels rise above the top
// row.
void shift_to_origin(SceneLayout* layout) {
  double min_x = 0, min_y = 0, max_x = 0, max_y = 0;
  auto extend = [&](double x, double y) {
    min_x = std::min(min_x, x);
    min_y = std::min(min_y, y);
    max_x = std::max(max_x, x);
    max_y = std::max(max_y, y);
  };
  for (const auto& b : layout->boxes) {
    extend(b.x, b.y);
    extend(b.x + b.w, b.y + b.h);
  }
  for (const auto& r : layout->edges) {
    for (const auto& p : r.path) extend(p.x, p.y);
    extend(r.lx, r.ly);
    extend(r.lx + r.lw, r.ly + r.lh);
  }
  for (auto& b : layout->boxes) {
    b.x -= min_x;
    b.y -= min_y;
  }
  for (auto& r : layout->edges) {
    for (auto& p : r.path) {
      p.x -= min_x;
      p.y -= min_y;
    }
    r.lx -= min_x;
    r.ly -= min_y;
  }
  layout->width = max_x - min_x;
  layout->height = max_y - min_y;
}

}  // namespace

SceneLayout layout_scene(const SceneGraph& g, const SubGraph& sub) {
  SceneLayout out;
  out.boxes = layout_subgraph(g, sub);
  EdgeRouter router(&out);
  router.collect_edges(sub);
  router.assign_ports();
  router.route_all();
  shift_to_origin(&out);
  return out;
}

}  // namespace cohex::explain
