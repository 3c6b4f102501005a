#include "explain/render.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <set>

#include "eval/svg.h"

namespace cohex::explain {

namespace {

using eval::xml_escape;

const char* const kFont = "DejaVu Sans, Verdana, Arial, sans-serif";
constexpr double kTimelineWidth = 400;  // left panel
constexpr double kRowHeight = 22;       // one plan step
constexpr double kLevelGap = 70;        // vertical room between layers (edge labels)
constexpr double kMargin = 20;

size_t utf8_length(const std::string& s) {
  size_t n = 0;
  for (unsigned char c : s) n += (c & 0xC0) != 0x80;
  return n;
}

// A conservative width estimate: DejaVu Sans, the font Debian's Chromium falls back to, is
// about 0.6 em wide per character on average; bold a little more.
double text_width(const std::string& s, double size, bool bold = false) {
  return static_cast<double>(utf8_length(s)) * size * (bold ? 0.66 : 0.6);
}

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f", v);
  std::string s = buf;
  if (s.size() > 2 && s.compare(s.size() - 2, 2, ".0") == 0) s.resize(s.size() - 2);
  return s;
}

std::string text_el(
    double x, double y, const std::string& s, double size, const std::string& extra = "") {
  return "<text x=\"" + num(x) + "\" y=\"" + num(y) + "\" font-size=\"" + num(size) + "\"" +
         (extra.empty() ? "" : " " + extra) + ">" + xml_escape(s) + "</text>\n";
}

// Text whose content is already markup (tspans for E^π and the like).
std::string markup_el(
    double x, double y, const std::string& markup, double size, const std::string& extra) {
  return "<text x=\"" + num(x) + "\" y=\"" + num(y) + "\" font-size=\"" + num(size) + "\" " +
         extra + ">" + markup + "</text>\n";
}

// "E" with a superscript (and an optional subscript), as the paper writes E^π, E^{O_i}, E^t.
std::string math(const std::string& sup, const std::string& sub = "") {
  std::string m =
      "E<tspan baseline-shift=\"super\" font-size=\"70%\">" + xml_escape(sup) + "</tspan>";
  if (!sub.empty()) {
    m += "<tspan baseline-shift=\"sub\" font-size=\"70%\">" + xml_escape(sub) + "</tspan>";
  }
  return m;
}

std::string rect_el(double x, double y, double w, double h, const std::string& extra) {
  return "<rect x=\"" + num(x) + "\" y=\"" + num(y) + "\" width=\"" + num(w) + "\" height=\"" +
         num(h) + "\" " + extra + "/>\n";
}

bool is_support(datagen::Relation r) {
  return r == datagen::Relation::kInside || r == datagen::Relation::kOnTop;
}

std::string relation_label(datagen::Relation r) {
  switch (r) {
    case datagen::Relation::kInside:
      return "inside";
    case datagen::Relation::kOnTop:
      return "on top of";
    case datagen::Relation::kLeftOf:
      return "left of";
    case datagen::Relation::kRightOf:
      return "right of";
    case datagen::Relation::kBeside:
      return "beside";
  }
  return "";
}

std::vector<std::string> node_states(const SceneGraph& g,
                                     const std::string& id,
                                     const SubGraph& sub) {
  if (id == datagen::kGripperId && sub.held.empty()) return {"empty"};
  const GraphNode* n = g.find(id);
  return n ? n->states : std::vector<std::string>{};
}

std::string node_name(const SceneGraph& g, const std::string& id) {
  const GraphNode* n = g.find(id);
  return n ? n->name : id;
}

// The support edges drawn: in/on edges between shown nodes, without those implied by nesting
// (X on Y, Y in Z makes "X in Z" redundant in a picture that shows both).
std::vector<datagen::GraphEdge> drawn_support(const SubGraph& sub, int* hidden) {
  std::vector<datagen::GraphEdge> sup;
  for (const auto& e : sub.edges) {
    if (is_support(e.relation)) sup.push_back(e);
  }
  std::vector<datagen::GraphEdge> out;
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

}  // namespace

bool boxes_overlap(const NodeBox& a, const NodeBox& b) {
  return a.x < b.x + b.w && b.x < a.x + a.w && a.y < b.y + b.h && b.y < a.y + a.h;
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

std::vector<NodeBox> layout_subgraph(const SceneGraph& g, const SubGraph& sub, double gap) {
  int hidden = 0;
  const std::vector<datagen::GraphEdge> sup = drawn_support(sub, &hidden);
  std::map<std::string, int> level;
  for (const auto& id : sub.nodes) level[id] = 0;
  // Longest-path layering: what rests on or in something sits one layer above it.
  for (size_t round = 0; round < sub.nodes.size(); ++round) {
    for (const auto& e : sup) {
      if (level.count(e.source) && level.count(e.target)) {
        level[e.source] = std::max(level[e.source], level[e.target] + 1);
      }
    }
  }
  // A vertex that only a spatial edge links to the rest (a tomato left of the bread, whose own
  // support the filter left out) goes into its partner's layer, beside it, so that the edge
  // is a short horizontal line rather than a diagonal across other edges.
  std::map<std::string, std::string> partner;
  auto in_support = [&](const std::string& id) {
    for (const auto& e : sup) {
      if (e.source == id || e.target == id) return true;
    }
    return false;
  };
  for (const auto& e : sub.edges) {
    if (is_support(e.relation) || !level.count(e.source) || !level.count(e.target)) continue;
    for (const auto& [x, y] : {std::pair(e.source, e.target), std::pair(e.target, e.source)}) {
      if (!in_support(x) && in_support(y) && !partner.count(x)) {
        partner[x] = y;
        level[x] = level[y];
      }
    }
  }
  std::map<std::string, NodeBox> boxes;
  int max_level = 0;
  for (const auto& id : sub.nodes) {
    NodeBox b;
    b.id = id;
    b.level = level[id];
    max_level = std::max(max_level, b.level);
    double w = text_width(node_name(g, id), 13, true);
    auto states = node_states(g, id, sub);
    for (const auto& s : states) w = std::max(w, text_width(s, 11));
    b.w = std::max(90.0, w + 20);
    b.h = 26 + 14.0 * static_cast<double>(states.size());
    boxes[id] = b;
  }
  auto spatial_between = [&](const std::string& a, const std::string& b) -> double {
    for (const auto& e : sub.edges) {
      if (is_support(e.relation)) continue;
      if ((e.source == a && e.target == b) || (e.source == b && e.target == a)) {
        return text_width(relation_label(e.relation), 11) + 24;
      }
    }
    return 0;
  };
  // Rows from the top (highest layer) down; row heights are their tallest box.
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
  std::vector<NodeBox> out;
  for (int l = 0; l <= max_level; ++l) {
    // Order: layer 0 as the graph lists it; higher layers by the position of what they rest
    // on, so that edges stay short and do not cross.
    std::vector<std::pair<double, std::string>> row;
    double next = 0;
    for (const auto& id : sub.nodes) {
      if (boxes[id].level != l) continue;
      double want = next, n = 0, sum = 0;
      for (const auto& e : sup) {
        if (e.source != id) continue;
        for (const auto& placed : out) {
          if (placed.id == e.target) {
            sum += placed.x + placed.w / 2;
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
    double right = -1e9;
    std::string prev;
    for (const auto& [want, id] : row) {
      NodeBox b = boxes[id];
      double g_min = prev.empty() ? 0 : std::max(gap, spatial_between(prev, id));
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

struct Rect {
  double x, y, w, h;
  bool overlaps(const Rect& o) const {
    return x < o.x + o.w && o.x < x + w && y < o.y + o.h && o.y < y + h;
  }
};

// Draws the sub-graph at (x0, y0); returns the SVG and sets the bottom-right extent.
std::string subgraph_svg(const SceneGraph& g,
                         const SubGraph& sub,
                         double x0,
                         double y0,
                         double* width,
                         double* height,
                         double* above) {
  std::vector<NodeBox> boxes = layout_subgraph(g, sub);
  std::map<std::string, NodeBox> at;
  double w = 0, h = 0;
  for (auto& b : boxes) {
    b.x += x0;
    b.y += y0;
    at[b.id] = b;
    w = std::max(w, b.x + b.w - x0);
    h = std::max(h, b.y + b.h - y0);
  }
  std::vector<Rect> taken;
  for (const auto& b : boxes) taken.push_back({b.x, b.y, b.w, b.h});
  std::string edges_svg, labels_svg;
  auto place_label = [&](const std::string& label,
                         const std::vector<std::pair<double, double>>& spots) {
    double lw = text_width(label, 11) + 8, lh = 15;
    Rect r{spots[0].first - lw / 2, spots[0].second - lh / 2, lw, lh};
    for (const auto& [cx, cy] : spots) {
      Rect c{cx - lw / 2, cy - lh / 2, lw, lh};
      bool clash = false;
      for (const auto& t : taken) clash = clash || c.overlaps(t);
      if (!clash) {
        r = c;
        break;
      }
    }
    taken.push_back(r);
    labels_svg += rect_el(r.x, r.y, r.w, r.h, "rx=\"3\" fill=\"#ffffff\" fill-opacity=\"0.92\"");
    labels_svg += text_el(r.x + r.w / 2, r.y + 11.5, label, 11,
                          "text-anchor=\"middle\" fill=\"#37474f\" font-style=\"italic\"");
  };
  int hidden = 0;
  std::vector<datagen::GraphEdge> sup = drawn_support(sub, &hidden);
  std::map<std::string, int> incoming, used;
  for (const auto& e : sup) incoming[e.target]++;
  for (const auto& e : sup) {
    if (!at.count(e.source) || !at.count(e.target)) continue;
    const NodeBox& s = at[e.source];
    const NodeBox& t = at[e.target];
    int k = used[e.target]++;
    double sx = s.x + s.w / 2, tx = t.x + t.w * (k + 1) / (incoming[e.target] + 1.0);
    // The source rests on the target and so is drawn above it (layout_subgraph); a graph with
    // two supports for one object may break that, and then the edge goes upwards.
    bool down = s.y < t.y;
    double sy = down ? s.y + s.h : s.y, ty = down ? t.y : t.y + t.h;
    edges_svg += "<line x1=\"" + num(sx) + "\" y1=\"" + num(sy) + "\" x2=\"" + num(tx) +
                 "\" y2=\"" + num(ty) +
                 "\" stroke=\"#455a64\" stroke-width=\"1.6\" marker-end=\"url(#arrow)\"/>\n";
    std::vector<std::pair<double, double>> spots;
    for (double f : {0.5, 0.35, 0.65, 0.25, 0.75}) {
      spots.push_back({sx + (tx - sx) * f, sy + (ty - sy) * f});
    }
    place_label(relation_label(e.relation), spots);
  }
  int arc = 0;
  for (const auto& e : sub.edges) {
    if (is_support(e.relation) || !at.count(e.source) || !at.count(e.target)) continue;
    const NodeBox& a = at[e.source];
    const NodeBox& b = at[e.target];
    std::string style =
        "fill=\"none\" stroke=\"#6a7fdb\" stroke-width=\"1.4\" "
        "stroke-dasharray=\"5 3\" marker-end=\"url(#arrow-s)\"";
    if (a.level == b.level) {
      bool a_left = a.x < b.x;
      const NodeBox& l = a_left ? a : b;
      const NodeBox& r = a_left ? b : a;
      bool adjacent = true;
      for (const auto& o : boxes) {
        if (o.level == a.level && o.x > l.x && o.x < r.x) adjacent = false;
      }
      if (adjacent) {
        double y = l.y + std::min(l.h, r.h) / 2;
        double x1 = a_left ? a.x + a.w : a.x, x2 = a_left ? b.x : b.x + b.w;
        edges_svg += "<line x1=\"" + num(x1) + "\" y1=\"" + num(y) + "\" x2=\"" + num(x2) +
                     "\" y2=\"" + num(y) + "\" " + style + "/>\n";
        place_label(relation_label(e.relation),
                    {{(x1 + x2) / 2, y - 11}, {(x1 + x2) / 2, y + 11}, {(x1 + x2) / 2, y - 26}});
        continue;
      }
      double x1 = a.x + a.w / 2, x2 = b.x + b.w / 2, top = std::min(a.y, b.y);
      double lift = 34 + 12.0 * (arc++ % 3);
      edges_svg += "<path d=\"M " + num(x1) + " " + num(a.y) + " Q " + num((x1 + x2) / 2) + " " +
                   num(top - 2 * lift) + " " + num(x2) + " " + num(b.y) + "\" " + style + "/>\n";
      place_label(relation_label(e.relation),
                  {{(x1 + x2) / 2, top - lift}, {(x1 + x2) / 2, top - lift - 16}});
      continue;
    }
    double x1 = a.x + a.w / 2, y1 = a.y < b.y ? a.y + a.h : a.y;
    double x2 = b.x + b.w / 2, y2 = a.y < b.y ? b.y : b.y + b.h;
    edges_svg += "<line x1=\"" + num(x1) + "\" y1=\"" + num(y1) + "\" x2=\"" + num(x2) +
                 "\" y2=\"" + num(y2) + "\" " + style + "/>\n";
    place_label(relation_label(e.relation),
                {{(x1 + x2) / 2, (y1 + y2) / 2}, {x1 + (x2 - x1) * 0.3, y1 + (y2 - y1) * 0.3}});
  }
  std::string nodes_svg;
  for (const auto& b : boxes) {
    bool arg = std::find(sub.arguments.begin(), sub.arguments.end(), b.id) != sub.arguments.end();
    bool gripper = b.id == datagen::kGripperId;
    std::string fill = gripper ? "#fff8e1" : arg ? "#e8f5e9" : "#f5f5f5";
    std::string stroke = gripper ? "#f9a825" : arg ? "#2e7d32" : "#9e9e9e";
    nodes_svg += rect_el(b.x, b.y, b.w, b.h,
                         "rx=\"6\" fill=\"" + fill + "\" stroke=\"" + stroke +
                             "\" stroke-width=\"" + (arg ? "2" : "1.2") + "\"");
    nodes_svg += text_el(b.x + b.w / 2, b.y + 17, node_name(g, b.id), 13,
                         "text-anchor=\"middle\" font-weight=\"bold\" fill=\"#212121\"");
    double ty = b.y + 32;
    for (const auto& s : node_states(g, b.id, sub)) {
      nodes_svg += text_el(b.x + b.w / 2, ty, s, 11, "text-anchor=\"middle\" fill=\"#5d4037\"");
      ty += 14;
    }
  }
  double min_y = y0;
  for (const auto& t : taken) {
    w = std::max(w, t.x + t.w - x0);
    min_y = std::min(min_y, t.y);
  }
  *above = y0 - min_y;
  std::string out = edges_svg + nodes_svg + labels_svg;
  if (hidden > 0) {
    out += text_el(x0, y0 + h + 22,
                   std::to_string(hidden) + " relation" + (hidden == 1 ? "" : "s") +
                       " implied by nesting not drawn",
                   11, "fill=\"#757575\"");
    h += 22;
  }
  *width = w;
  *height = h;
  return out;
}

std::string verdict_words(Coherence c) {
  switch (c) {
    case Coherence::kE:
      return "⊨ supported";
    case Coherence::kN:
      return "⊭ not supported";
    case Coherence::kC:
      return "⊥ contradicted";
  }
  return "";
}

int shown_step(const ExplanationResult& r) { return r.refined ? r.refined->step : r.failure_step; }

std::string how_words(const std::string& how) {
  if (how == "kept") return "the explanation as it was given";
  if (how == "template") return "the contradicted or unsupported text replaced by the template";
  if (how == "single part") return "found by the key-frame search (one graphic part alone)";
  if (how == "template + key-frame search") return "the template, found by the key-frame search";
  if (how == "template single part") return "the template, one graphic part alone";
  return "found by the key-frame search";
}

}  // namespace

std::string explanation_svg(const Episode& ep, const ExplanationResult& r) {
  const int shown = shown_step(r);
  const int n = static_cast<int>(ep.plan.size());
  const SubGraph sub = observation_subgraph(ep, shown);
  const SceneGraph& g = ep.after[static_cast<size_t>(shown)];
  const bool plan_part = !r.refined || r.refined->graphic != "observation";
  // The plan premise is the plan up to the failure, whichever step's scene is shown.
  const int plan_last = r.refined ? r.refined->plan_step : r.failure_step;
  std::string body;
  // Plan timeline.
  double top = 64;
  body += markup_el(kMargin, top - 14,
                    plan_part ? "Plan " + math("π") + ": steps 0–" + std::to_string(plan_last) +
                                    " of " + std::to_string(n)
                              : std::string("Plan (not part of the explanation shown)"),
                    14, "font-weight=\"bold\" fill=\"#263238\"");
  for (int k = 0; k < n; ++k) {
    const PlanStep& s = ep.plan[static_cast<size_t>(k)];
    double y = top + k * kRowHeight;
    bool failure = k == r.failure_step;
    bool is_shown = k == shown;
    if (failure || is_shown) {
      body += rect_el(kMargin, y, kTimelineWidth - kMargin, kRowHeight - 2,
                      std::string("rx=\"4\" fill=\"") + (failure ? "#fdecea" : "#e3f2fd") + "\"");
    }
    if (k > 0) {
      body += "<line x1=\"38\" y1=\"" + num(y - kRowHeight / 2 + 4) + "\" x2=\"38\" y2=\"" +
              num(y + 4) + "\" stroke=\"#b0bec5\" stroke-width=\"2\"/>\n";
    }
    bool key = std::find(r.key_frames.begin(), r.key_frames.end(), k) != r.key_frames.end();
    std::string fill = !s.executed ? "#ffffff" : !s.ok || failure ? "#c62828" : "#2e7d32";
    std::string stroke = s.executed ? fill : "#9e9e9e";
    double cy = y + kRowHeight / 2 - 1;
    if (key) {
      body += rect_el(32, cy - 6, 12, 12, "fill=\"" + fill + "\" stroke=\"" + stroke + "\"");
    } else {
      body += "<circle cx=\"38\" cy=\"" + num(cy) + "\" r=\"5.5\" fill=\"" + fill + "\" stroke=\"" +
              stroke + "\" stroke-width=\"1.5\"/>\n";
    }
    bool in_plan = plan_part && k <= plan_last;
    std::string colour = in_plan ? "#212121" : "#9e9e9e";
    std::string label = s.text;
    // Room for the tag at the right end of the row.
    size_t room = failure || is_shown ? 26 : 34;
    if (utf8_length(label) > room) label = label.substr(0, room - 1) + "…";
    body += text_el(52, cy + 4, s.time.empty() ? std::to_string(k) : s.time, 11,
                    "fill=\"" + colour + "\" font-family=\"DejaVu Sans Mono, monospace\"");
    body += text_el(96, cy + 4, label, 12,
                    "fill=\"" + colour + "\"" + (failure ? " font-weight=\"bold\"" : ""));
    std::string tag = failure && is_shown ? "failure · shown"
                      : failure           ? "failure"
                      : is_shown          ? "shown"
                                          : "";
    if (!tag.empty()) {
      body += text_el(kTimelineWidth - 4, cy + 4, tag, 10,
                      std::string("text-anchor=\"end\" font-weight=\"bold\" fill=\"") +
                          (failure ? "#c62828" : "#1565c0") + "\"");
    }
  }
  double legend_y = top + n * kRowHeight + 16;
  body += rect_el(kMargin + 4, legend_y - 9, 10, 10, "fill=\"#2e7d32\"");
  body +=
      text_el(kMargin + 20, legend_y, "key frame (scene graph changed)", 10, "fill=\"#546e7a\"");
  body += "<circle cx=\"" + num(kMargin + 9) + "\" cy=\"" + num(legend_y + 12) +
          "\" r=\"5\" fill=\"#2e7d32\"/>\n";
  body += text_el(kMargin + 20, legend_y + 16, "no change · red = failed · hollow = not executed",
                  10, "fill=\"#546e7a\"");
  double timeline_bottom = legend_y + 24;
  // Scene sub-graph.
  const double gx = kTimelineWidth + 40;
  const PlanStep& ss = ep.plan[static_cast<size_t>(shown)];
  std::string rest = " at step " + std::to_string(shown) +
                     (ss.time.empty() ? "" : " (" + ss.time + ")") + ": " + ss.text;
  std::string header = "Scene sub-graph EO" + rest;  // for its width
  body += markup_el(gx, top - 14,
                    "Scene sub-graph " + math("O", std::to_string(shown)) + xml_escape(rest), 14,
                    "font-weight=\"bold\" fill=\"#263238\"");
  double gw = 0, gh = 0, above = 0;
  // Drawn at 0 first: arcs of spatial edges and their labels may rise above the first layer,
  // and the group is shifted down by as much.
  std::string graph_svg = subgraph_svg(g, sub, gx, 0, &gw, &gh, &above);
  const double graph_y = top + 10 + above;
  body += "<g transform=\"translate(0 " + num(graph_y) + ")\">\n" + graph_svg + "</g>\n";
  double graph_bottom = graph_y + gh;
  double width = std::max(1000.0, gx + std::max(gw, text_width(header, 14, true)) + kMargin);
  // The final text, wrapped beneath.
  double y = std::max(timeline_bottom, graph_bottom) + 34;
  body += "<line x1=\"" + num(kMargin) + "\" y1=\"" + num(y - 20) + "\" x2=\"" +
          num(width - kMargin) + "\" y2=\"" + num(y - 20) +
          "\" stroke=\"#cfd8dc\" stroke-width=\"1\"/>\n";
  const int chars = static_cast<int>((width - 2 * kMargin) / (15 * 0.6));
  auto para = [&](const std::string& text, double size, const std::string& style) {
    for (const auto& line : wrap_text(text, static_cast<int>(chars * 15 / size))) {
      body += text_el(kMargin, y, line, size, style);
      y += size * 1.4;
    }
  };
  if (r.refined) {
    const Refined& f = *r.refined;
    para("Textual explanation", 13, "font-weight=\"bold\" fill=\"#263238\"");
    para(f.text, 16, f.coherent ? "fill=\"#1b5e20\"" : "fill=\"#424242\"");
    std::string part = f.graphic == "plan+observation" ? "plan and scene sub-graph"
                       : f.graphic == "plan"           ? "the plan alone"
                                                       : "the scene sub-graph alone";
    if (f.coherent) {
      para(verdict_words(Coherence::kE) + " by " + part + " at step " + std::to_string(f.step) +
               " — " + how_words(f.how),
           13, "fill=\"#2e7d32\" font-weight=\"bold\"");
    } else {
      para("Fallback: the template filled from the execution record; the classifier says " +
               verdict_words(f.verdict) + (f.outcome == "uncertain" ? " (uncertain)" : ""),
           13, "fill=\"#e65100\" font-weight=\"bold\"");
      para("No coherent explanation found: " + r.reason, 12, "fill=\"#c62828\"");
    }
    if (f.text != r.base_text || f.step != r.failure_step) {
      para("Original text (" + verdict_words(r.base_verdict) + " at the failure step " +
               std::to_string(r.failure_step) + "): " + r.base_text,
           12, "fill=\"#757575\"");
    }
  } else {
    para("Textual explanation (" + verdict_words(r.base_verdict) + ")", 13,
         "font-weight=\"bold\" fill=\"#263238\"");
    para(r.base_text, 16, "fill=\"#424242\"");
    para("No coherent explanation found: " + r.reason, 13, "fill=\"#c62828\" font-weight=\"bold\"");
  }
  double height = y + 10;
  std::string title = "Why the robot failed to " + ep.task + " — " +
                      ep.plan[static_cast<size_t>(r.failure_step)].text + " failed at step " +
                      std::to_string(r.failure_step);
  std::string svg = "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
  svg += "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" + num(width) + "\" height=\"" +
         num(height) + "\" viewBox=\"0 0 " + num(width) + " " + num(height) + "\" font-family=\"" +
         kFont + "\">\n";
  svg += "<title>" + xml_escape(title) + "</title>\n";
  svg +=
      "<defs><marker id=\"arrow\" viewBox=\"0 0 10 10\" refX=\"9\" refY=\"5\" markerWidth=\"7\" "
      "markerHeight=\"7\" orient=\"auto\"><path d=\"M0,0 L10,5 L0,10 z\" fill=\"#455a64\"/>"
      "</marker><marker id=\"arrow-s\" viewBox=\"0 0 10 10\" refX=\"9\" refY=\"5\" "
      "markerWidth=\"7\" markerHeight=\"7\" orient=\"auto\"><path d=\"M0,0 L10,5 L0,10 z\" "
      "fill=\"#6a7fdb\"/></marker></defs>\n";
  svg += rect_el(0, 0, width, height, "fill=\"#ffffff\"");
  svg += text_el(kMargin, 26, title, 17, "font-weight=\"bold\" fill=\"#102027\"");
  svg += body;
  svg += "</svg>\n";
  return svg;
}

namespace {

// "E^pi_9" -> E<sup>π</sup><sub>9</sub> (the names that explanation.json uses).
std::string html_name(const std::string& name) {
  if (name.rfind("E^", 0) != 0) return xml_escape(name);
  std::string rest = name.substr(2);
  size_t us = rest.find('_');
  std::string sup = rest.substr(0, us), sub = us == std::string::npos ? "" : rest.substr(us + 1);
  if (sup == "pi") sup = "π";
  return "E<sup>" + xml_escape(sup) + "</sup>" +
         (sub.empty() ? "" : "<sub>" + xml_escape(sub) + "</sub>");
}

}  // namespace

std::string explanation_html(const Episode& ep, const ExplanationResult& r) {
  std::string svg = explanation_svg(ep, r);
  // Inline SVG in HTML takes no XML prolog.
  if (svg.rfind("<?xml", 0) == 0) svg = svg.substr(svg.find('\n') + 1);
  auto e = [](const std::string& s) { return xml_escape(s); };
  std::string h = "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n";
  h += "<title>cohex explanation: " + e(ep.task) + "</title>\n<style>\n";
  h += "body{font-family:" + std::string(kFont) +
       ";margin:16px;color:#212121;background:#fafafa}\n"
       ".row{display:flex;gap:20px;align-items:flex-start}\n"
       ".fig{flex:0 1 auto;background:#fff;border:1px solid #e0e0e0;border-radius:6px;"
       "overflow:auto}\n.fig svg{display:block;max-width:100%;height:auto}\n"
       ".text{flex:1 1 360px;min-width:300px;font-size:14px}\n"
       ".text h2{font-size:16px;margin:0 0 8px}\n.text h3{font-size:14px;margin:14px 0 6px}\n"
       ".final{font-size:16px;padding:8px;border-radius:6px}\n"
       ".ok{background:#e8f5e9;border:1px solid #a5d6a7}\n"
       ".none{background:#fdecea;border:1px solid #ef9a9a}\n"
       ".fallback{background:#fff3e0;border:1px solid #ffcc80}\n"
       "table{border-collapse:collapse;font-size:12px;width:100%}\n"
       "td,th{border:1px solid #e0e0e0;padding:3px 5px;text-align:left;vertical-align:top}\n"
       "th{background:#eceff1}\ntd.n{text-align:right;font-variant-numeric:tabular-nums}\n"
       "</style>\n</head>\n<body>\n<div class=\"row\">\n<div class=\"fig\">\n";
  h += svg;
  h += "</div>\n<div class=\"text\">\n<h2>Textual explanation</h2>\n";
  h += "<p><b>Given</b> (" + e(verdict_words(r.base_verdict)) + " at the failure step " +
       std::to_string(r.failure_step) + "):<br>" + e(r.base_text) + "</p>\n";
  if (r.template_text) h += "<p><b>Template</b>: " + e(*r.template_text) + "</p>\n";
  if (r.refined && r.refined->coherent) {
    h += "<div class=\"final ok\"><b>Presented</b> (⊨, " + e(r.refined->graphic) + " at step " +
         std::to_string(r.refined->step) + ", " + e(r.refined->how) + "):<br>" +
         e(r.refined->text) + "</div>\n";
  } else if (r.refined) {
    h += "<div class=\"final fallback\"><b>Presented as the fallback</b> (the template, filled "
         "from the execution record; the classifier says " +
         std::string(coherence_symbol(r.refined->verdict)) +
         (r.refined->outcome == "uncertain" ? ", uncertain" : "") + "):<br>" + e(r.refined->text) +
         "</div>\n<p>No coherent explanation found: " + e(r.reason) + "</p>\n";
  } else {
    h += "<div class=\"final none\"><b>No coherent explanation found</b>: " + e(r.reason) +
         "</div>\n";
  }
  std::string searched;
  for (int s : r.searched) searched += (searched.empty() ? "" : ", ") + std::to_string(s);
  h += "<p>Key-frame search: " + (searched.empty() ? std::string("none") : "steps " + searched) +
       " · classifications: " + std::to_string(r.classifications) + "</p>\n";
  h += "<h3>Classifications</h3>\n<table>\n<tr><th>phase</th><th>step</th><th>premise</th>"
       "<th>label</th><th>P(⊥)</th><th>P(⊨)</th><th>P(⊭)</th></tr>\n";
  char buf[32];
  for (const auto& c : r.checks) {
    for (const auto& k : c.composition.classified) {
      h += "<tr><td>" + e(c.phase) + "</td><td>" + std::to_string(c.step) + "</td><td title=\"" +
           e(k.premise) + "\">" + html_name(k.premise_name) + "</td><td>" +
           coherence_symbol(k.result.label) + "</td>";
      for (double p : k.result.probs) {
        std::snprintf(buf, sizeof buf, "%.3f", p);
        h += "<td class=\"n\">" + std::string(buf) + "</td>";
      }
      h += "</tr>\n";
    }
  }
  h += "</table>\n</div>\n</div>\n</body>\n</html>\n";
  return h;
}

}  // namespace cohex::explain
