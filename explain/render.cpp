#include "explain/render.h"

#include <algorithm>
#include <cstdio>
#include <cstdlib>

#include "eval/svg.h"

namespace cohex::explain {

namespace {

using eval::xml_escape;

const char* const kFont = "DejaVu Sans, Verdana, Arial, sans-serif";
constexpr double kTimelineWidth = 400;  // left panel of the SVG
constexpr double kStepTextX = 100;      // where a step's text starts in the timeline
constexpr double kStepMarkerX = 46;     // the centre of a step's marker (the number is left of it)
constexpr double kLineHeight = 15;      // one line of a step's text
constexpr double kMargin = 20;
constexpr double kMinWidth = 1000;  // of the standalone SVG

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

std::string path_d(const EdgeRoute& r) {
  std::string d;
  for (size_t k = 0; k < r.path.size(); ++k) {
    d += (k == 0 ? "M " : " L ") + num(r.path[k].x) + " " + num(r.path[k].y);
  }
  return d;
}

const char* const kMarkers =
    "<defs><marker id=\"arrow\" viewBox=\"0 0 10 10\" refX=\"9\" refY=\"5\" markerWidth=\"7\" "
    "markerHeight=\"7\" orient=\"auto\"><path d=\"M0,0 L10,5 L0,10 z\" fill=\"#455a64\"/>"
    "</marker><marker id=\"arrow-s\" viewBox=\"0 0 10 10\" refX=\"9\" refY=\"5\" "
    "markerWidth=\"7\" markerHeight=\"7\" orient=\"auto\"><path d=\"M0,0 L10,5 L0,10 z\" "
    "fill=\"#6a7fdb\"/></marker></defs>\n";

const char* const kSupportStyle =
    "fill=\"none\" stroke=\"#455a64\" stroke-width=\"1.6\" marker-end=\"url(#arrow)\"";
const char* const kSpatialStyle =
    "fill=\"none\" stroke=\"#6a7fdb\" stroke-width=\"1.4\" stroke-dasharray=\"5 3\" "
    "marker-end=\"url(#arrow-s)\"";

struct BoxColours {
  const char* fill;
  const char* stroke;
};

BoxColours colours(bool gripper, bool argument) {
  if (gripper) return {"#fff8e1", "#f9a825"};
  if (argument) return {"#e8f5e9", "#2e7d32"};
  return {"#f5f5f5", "#9e9e9e"};
}

std::string box_el(double x, double y, double w, double h, bool gripper, bool argument) {
  BoxColours c = colours(gripper, argument);
  return rect_el(x, y, w, h,
                 std::string("rx=\"6\" fill=\"") + c.fill + "\" stroke=\"" + c.stroke +
                     "\" stroke-width=\"" + (argument ? "2" : "1.2") + "\"");
}

// The legend of the scene graph: what the box colours and the two kinds of edge mean. Drawn at
// (x0, y0) in two columns; sets its size.
std::string legend_svg(double x0, double y0, double* width, double* height) {
  std::string s;
  const double col = 215;
  struct Item {
    bool gripper, argument;
    const char* text;
  };
  const Item boxes[] = {{false, true, "argument of the action"},
                        {true, false, "robot gripper"},
                        {false, false, "related object"}};
  for (int k = 0; k < 3; ++k) {
    double y = y0 + 18.0 * k;
    s += box_el(x0, y, 22, 13, boxes[k].gripper, boxes[k].argument);
    s += text_el(x0 + 30, y + 11, boxes[k].text, 11, "fill=\"#546e7a\"");
  }
  const double ex = x0 + col;
  s += "<path d=\"M " + num(ex) + " " + num(y0 + 6) + " L " + num(ex + 26) + " " + num(y0 + 6) +
       "\" " + kSupportStyle + "/>\n";
  s += text_el(ex + 34, y0 + 10, "rests on / inside (drawn above it)", 11, "fill=\"#546e7a\"");
  s += "<path d=\"M " + num(ex) + " " + num(y0 + 24) + " L " + num(ex + 26) + " " + num(y0 + 24) +
       "\" " + kSpatialStyle + "/>\n";
  s += text_el(ex + 34, y0 + 28, "beside / left of / right of", 11, "fill=\"#546e7a\"");
  *width = col + 34 + text_width("rests on / inside (drawn above it)", 11);
  *height = 3 * 18 - 5;
  return s;
}

// The scene sub-graph with its legend at the origin; sets the size.
std::string scene_svg(const SceneGraph& g, const SubGraph& sub, double* width, double* height) {
  const SceneLayout lay = layout_scene(g, sub);
  std::string edges, labels, nodes;
  for (const auto& r : lay.edges) {
    edges +=
        "<path d=\"" + path_d(r) + "\" " + (r.support ? kSupportStyle : kSpatialStyle) + "/>\n";
    labels += rect_el(r.lx, r.ly, r.lw, r.lh, "rx=\"3\" fill=\"#ffffff\" fill-opacity=\"0.92\"");
    labels += text_el(r.lx + r.lw / 2, r.ly + 11.5, r.label, 11,
                      "text-anchor=\"middle\" fill=\"#37474f\" font-style=\"italic\"");
  }
  for (const auto& b : lay.boxes) {
    nodes += box_el(b.x, b.y, b.w, b.h, b.gripper, b.argument);
    nodes += text_el(b.x + b.w / 2, b.y + 17, b.name, 13,
                     "text-anchor=\"middle\" font-weight=\"bold\" fill=\"#212121\"");
    double ty = b.y + 32;
    for (const auto& s : b.lines) {
      nodes += text_el(b.x + b.w / 2, ty, s, 11, "text-anchor=\"middle\" fill=\"#5d4037\"");
      ty += 14;
    }
  }
  std::string out = edges + nodes + labels;
  double y = lay.height + 18;
  if (lay.hidden > 0) {
    out += text_el(0, y,
                   std::to_string(lay.hidden) + " relation" + (lay.hidden == 1 ? "" : "s") +
                       " implied by nesting not drawn",
                   11, "fill=\"#757575\"");
    y += 12;
  }
  double lw = 0, lh = 0;
  out += legend_svg(0, y, &lw, &lh);
  *width = std::max(lay.width, lw) + 2;  // room for a 2 px stroke at the right edge
  *height = y + lh + 2;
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

// `v` with as many decimals (two at least) as it takes to print it below `threshold` when it
// is below it, so that a margin of 0.0996 under 0.1 does not read "0.10 < 0.1".
std::string decimals(double v, double threshold) {
  char buf[32];
  for (int d = 2; d < 9; ++d) {
    std::snprintf(buf, sizeof buf, "%.*f", d, v);
    if (!(v < threshold) || std::strtod(buf, nullptr) < threshold) break;
  }
  return buf;
}

std::string threshold_text(double threshold) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", threshold);
  return buf;
}

// A verdict stated no more firmly than the classifier gave it: "⊨ supported" when the label
// carrying it had the margin, else "uncertain (margin 0.03 < 0.1), leaning ⊨" (no word of
// support or contradiction, only the symbol the classifier leaned to).
std::string stated_verdict(Coherence c, bool certain, double margin, double threshold) {
  if (certain) return verdict_words(c);
  return "uncertain (margin " + decimals(margin, threshold) + " < " + threshold_text(threshold) +
         "), leaning " + coherence_symbol(c);
}

std::string base_verdict(const ExplanationResult& r) {
  return stated_verdict(r.base_verdict, r.base_certain, r.base_margin, r.min_margin);
}

// What became of the given text.
std::string resolution_words(const ExplanationResult& r) {
  if (!r.refined) return "nothing presented";
  const Refined& f = *r.refined;
  switch (f.how) {
    case Resolution::kKept:
      return "kept as given";
    case Resolution::kKeyFrameSearch:
    case Resolution::kSinglePart:
      return "kept as given: the key-frame search found a graphic for it at step " +
             std::to_string(f.step);
    case Resolution::kTemplateFallback:
      return "replaced by the template, presented as the fallback";
    default:
      return "replaced by the template";
  }
}

// The verdict on what is presented, as stated_verdict says it.
std::string refined_verdict(const ExplanationResult& r) {
  const Refined& f = *r.refined;
  return stated_verdict(f.verdict, f.coherent || f.margin >= r.min_margin, f.margin, r.min_margin);
}

int shown_step(const ExplanationResult& r) { return r.refined ? r.refined->step : r.failure_step; }

std::string how_words(Resolution how) {
  switch (how) {
    case Resolution::kKept:
      return "the explanation as it was given";
    case Resolution::kTemplate:
      return "the contradicted or unsupported text replaced by the template";
    case Resolution::kSinglePart:
      return "found by the key-frame search (one graphic part alone)";
    case Resolution::kTemplateSearch:
      return "the template, found by the key-frame search";
    case Resolution::kTemplateSinglePart:
      return "the template, one graphic part alone";
    default:
      return "found by the key-frame search";
  }
}

// The graphic parts that carried the verdict, as the figure's verdict line names them.
std::string parts_words(GraphicParts parts) {
  switch (parts) {
    case GraphicParts::kPlanAndObservation:
      return "plan and scene sub-graph";
    case GraphicParts::kPlan:
      return "the plan alone";
    default:
      return "the scene sub-graph alone";
  }
}

// One plan step as both figures draw it.
struct StepView {
  bool failure = false, shown = false, key = false, in_plan = false;
  std::string fill, stroke;  // of its marker: green done, red failed, hollow not executed
  std::string tag;           // "failure", "shown", "failure · shown" or ""
  std::string time;          // its time, or its index
};

StepView step_view(const Episode& ep, const ExplanationResult& r, int k) {
  const PlanStep& s = ep.plan[static_cast<size_t>(k)];
  const int shown = shown_step(r);
  const bool plan_part = !r.refined || r.refined->graphic != GraphicParts::kObservation;
  // The plan premise is the plan up to the failure, whichever step's scene is shown.
  const int plan_last = r.refined ? r.refined->plan_step : r.failure_step;
  StepView v;
  v.failure = k == r.failure_step;
  v.shown = k == shown;
  v.key = std::find(r.key_frames.begin(), r.key_frames.end(), k) != r.key_frames.end();
  v.in_plan = plan_part && k <= plan_last;
  v.fill = !s.executed ? "#ffffff" : !s.ok || v.failure ? "#c62828" : "#2e7d32";
  v.stroke = s.executed ? v.fill : "#9e9e9e";
  v.tag = v.failure && v.shown ? "failure · shown" : v.failure ? "failure" : v.shown ? "shown" : "";
  v.time = s.time.empty() ? std::to_string(k) : s.time;
  return v;
}

std::string marker_el(const StepView& v, double cx, double cy) {
  if (v.key) {
    return rect_el(cx - 6, cy - 6, 12, 12, "fill=\"" + v.fill + "\" stroke=\"" + v.stroke + "\"");
  }
  return "<circle cx=\"" + num(cx) + "\" cy=\"" + num(cy) + "\" r=\"5.5\" fill=\"" + v.fill +
         "\" stroke=\"" + v.stroke + "\" stroke-width=\"1.5\"/>\n";
}

std::string plan_heading(const ExplanationResult& r, int steps, bool svg) {
  const bool plan_part = !r.refined || r.refined->graphic != GraphicParts::kObservation;
  if (!plan_part) return "Plan (not part of the explanation shown)";
  const int plan_last = r.refined ? r.refined->plan_step : r.failure_step;
  return "Plan " + (svg ? math("π") : std::string("E<sup>π</sup>")) + ": steps 0–" +
         std::to_string(plan_last) + " of " + std::to_string(steps);
}

std::string title_of(const Episode& ep, const ExplanationResult& r) {
  return "Why the robot failed to " + ep.task + " — " +
         ep.plan[static_cast<size_t>(r.failure_step)].text + " failed at step " +
         std::to_string(r.failure_step);
}

// "model M · episode file F · index K · family X (variant v)", the parts known.
std::string meta_of(const Episode& ep, const FigureInfo& info) {
  std::vector<std::string> parts;
  if (!info.model.empty()) parts.push_back("model " + info.model);
  if (!info.episode_file.empty()) parts.push_back("episode file " + info.episode_file);
  if (info.index >= 0) parts.push_back("index " + std::to_string(info.index));
  if (!ep.failure_type.empty()) {
    parts.push_back("failure family " + ep.failure_type +
                    (ep.variant.empty() ? "" : " (variant " + ep.variant + ")"));
  }
  std::string s;
  for (const auto& p : parts) s += (s.empty() ? "" : " · ") + p;
  return s;
}

std::string scene_rest(const Episode& ep, int shown) {
  const PlanStep& ss = ep.plan[static_cast<size_t>(shown)];
  return " at step " + std::to_string(shown) + (ss.time.empty() ? "" : " (" + ss.time + ")") +
         ": " + ss.text;
}

// How many characters of `size` px text fit in `room` px (text_width's estimate).
int chars_for(double room, double size, bool bold = false) {
  return static_cast<int>(room / (size * (bold ? 0.66 : 0.6)));
}

// The title, the meta line and the warning, wrapped to the figure's width, from y = 26 down;
// sets `*y` under them.
std::string header_svg(const Episode& ep,
                       const ExplanationResult& r,
                       const FigureInfo& info,
                       double width,
                       double* y) {
  std::string body;
  *y = 26;
  for (const auto& line : wrap_text(title_of(ep, r), chars_for(width - 2 * kMargin, 17, true))) {
    body += text_el(kMargin, *y, line, 17, "font-weight=\"bold\" fill=\"#102027\"");
    *y += 22;
  }
  for (const auto& line : wrap_text(meta_of(ep, info), chars_for(width - 2 * kMargin, 12))) {
    body += text_el(kMargin, *y - 4, line, 12, "fill=\"#546e7a\"");
    *y += 16;
  }
  if (!info.warning.empty()) {
    for (const auto& line :
         wrap_text("Warning: " + info.warning, chars_for(width - 2 * kMargin, 13, true))) {
      body += text_el(kMargin, *y, line, 13, "font-weight=\"bold\" fill=\"#b71c1c\"");
      *y += 18;
    }
  }
  return body;
}

// One step of the plan timeline at `row` (its highlight, the line from the previous marker at
// `*prev_cy`, its marker, number, time, text and tag); returns its markup and sets `*height`.
std::string timeline_step_svg(const Episode& ep,
                              const ExplanationResult& r,
                              int k,
                              double row,
                              double* prev_cy,
                              double* height) {
  const StepView v = step_view(ep, r, k);
  const std::vector<std::string> lines = wrap_text(
      ep.plan[static_cast<size_t>(k)].text, chars_for(kTimelineWidth - kStepTextX - 6, 12, true));
  const double h = 7 + kLineHeight * std::max<size_t>(1, lines.size()) + (v.tag.empty() ? 0 : 12);
  std::string body;
  if (v.failure || v.shown) {
    body += rect_el(kMargin, row, kTimelineWidth - kMargin, h - 2,
                    std::string("rx=\"4\" fill=\"") + (v.failure ? "#fdecea" : "#e3f2fd") + "\"");
  }
  const double cy = row + 10;
  if (*prev_cy >= 0) {
    body += "<line x1=\"" + num(kStepMarkerX) + "\" y1=\"" + num(*prev_cy + 6) + "\" x2=\"" +
            num(kStepMarkerX) + "\" y2=\"" + num(cy - 6) +
            "\" stroke=\"#b0bec5\" stroke-width=\"2\"/>\n";
  }
  *prev_cy = cy;
  body += marker_el(v, kStepMarkerX, cy);
  const std::string colour = v.in_plan ? "#212121" : "#9e9e9e";
  // The step's number, as "failure step N" and the plan heading count.
  body += text_el(kStepMarkerX - 10, cy + 4, std::to_string(k), 11,
                  "text-anchor=\"end\" font-weight=\"bold\" fill=\"" + colour + "\"");
  body += text_el(kStepMarkerX + 12, cy + 4, v.time, 11,
                  "fill=\"" + colour + "\" font-family=\"DejaVu Sans Mono, monospace\"");
  double ly = cy + 4;
  for (const auto& line : lines) {
    body += text_el(kStepTextX, ly, line, 12,
                    "fill=\"" + colour + "\"" + (v.failure ? " font-weight=\"bold\"" : ""));
    ly += kLineHeight;
  }
  if (!v.tag.empty()) {
    body += text_el(
        kStepTextX, ly - 2, v.tag, 10,
        std::string("font-weight=\"bold\" fill=\"") + (v.failure ? "#c62828" : "#1565c0") + "\"");
  }
  *height = h;
  return body;
}

// The plan timeline under its heading, from `top`: every step's text in full, wrapped, the tag
// under the text, and the legend of the markers; sets `*bottom` under the legend.
std::string timeline_svg(const Episode& ep,
                         const ExplanationResult& r,
                         double top,
                         double* bottom) {
  const int n = static_cast<int>(ep.plan.size());
  std::string body = markup_el(kMargin, top - 14, plan_heading(r, n, true), 14,
                               "font-weight=\"bold\" fill=\"#263238\"");
  double row = top;
  double prev_cy = -1;
  for (int k = 0; k < n; ++k) {
    double h = 0;
    body += timeline_step_svg(ep, r, k, row, &prev_cy, &h);
    row += h;
  }
  const double legend_y = row + 16;
  body += rect_el(kMargin + 4, legend_y - 9, 10, 10, "fill=\"#2e7d32\"");
  body +=
      text_el(kMargin + 20, legend_y, "key frame (scene graph changed)", 10, "fill=\"#546e7a\"");
  body += "<circle cx=\"" + num(kMargin + 9) + "\" cy=\"" + num(legend_y + 12) +
          "\" r=\"5\" fill=\"#2e7d32\"/>\n";
  body += text_el(kMargin + 20, legend_y + 16, "no change · red = failed · hollow = not executed",
                  10, "fill=\"#546e7a\"");
  body +=
      text_el(kMargin + 20, legend_y + 32,
              "number: the step, as in “failure step N”; then its time", 10, "fill=\"#546e7a\"");
  *bottom = legend_y + 40;
  return body;
}

// The scene sub-graph's heading at (gx, top - 14), wrapped to the room right of the timeline;
// sets `*y` under it.
std::string scene_heading_svg(
    const Episode& ep, int shown, double gx, double width, double top, double* y) {
  std::string body;
  double hy = top - 14;
  std::vector<std::string> heading = wrap_text("Scene sub-graph EO" + scene_rest(ep, shown),
                                               chars_for(width - gx - kMargin, 14, true));
  for (size_t k = 0; k < heading.size(); ++k) {
    std::string line = xml_escape(heading[k]);
    // The first line starts with "Scene sub-graph EO", drawn as E^{O_j}.
    if (k == 0) line = "Scene sub-graph " + math("O", std::to_string(shown)) + line.substr(18);
    body += markup_el(gx, hy, line, 14, "font-weight=\"bold\" fill=\"#263238\"");
    hy += 19;
  }
  *y = hy;
  return body;
}

// Paragraphs of the final text, wrapped to the figure's width, from `*y` down.
class Paragraphs {
 public:
  Paragraphs(double width, double y) : width_(width), y_(y) {}
  void add(const std::string& text, double size, const std::string& style) {
    for (const auto& line : wrap_text(text, chars_for(width_ - 2 * kMargin, size, true))) {
      body_ += text_el(kMargin, y_, line, size, style);
      y_ += size * 1.4;
    }
  }
  const std::string& body() const { return body_; }
  double y() const { return y_; }

 private:
  double width_, y_;
  std::string body_;
};

// The textual explanation presented, its verdict and how it was found (or the fallback and
// why nothing coherent was), and the given text when it was not presented as it was.
void final_text_svg(const ExplanationResult& r, Paragraphs* para) {
  if (!r.refined) {
    para->add("Textual explanation (" + base_verdict(r) + ")", 13,
              "font-weight=\"bold\" fill=\"#263238\"");
    para->add(r.base_text, 16, "fill=\"#424242\"");
    para->add("No coherent explanation found: " + r.reason, 13,
              "fill=\"#c62828\" font-weight=\"bold\"");
    return;
  }
  const Refined& f = *r.refined;
  para->add("Textual explanation", 13, "font-weight=\"bold\" fill=\"#263238\"");
  para->add(f.text, 16, f.coherent ? "fill=\"#1b5e20\"" : "fill=\"#424242\"");
  const std::string part = parts_words(f.graphic);
  if (f.coherent) {
    para->add(verdict_words(Coherence::kE) + " by " + part + " at step " + std::to_string(f.step) +
                  " — " + how_words(f.how),
              13, "fill=\"#2e7d32\" font-weight=\"bold\"");
  } else {
    para->add("Fallback: the template filled from the execution record; the classifier says " +
                  refined_verdict(r),
              13, "fill=\"#e65100\" font-weight=\"bold\"");
    para->add("No coherent explanation found: " + r.reason, 12, "fill=\"#c62828\"");
  }
  if (f.text != r.base_text || f.step != r.failure_step || !r.base_certain) {
    para->add("Given text (" + base_verdict(r) + " at the failure step " +
                  std::to_string(r.failure_step) + "; " + resolution_words(r) + "): " + r.base_text,
              12, "fill=\"#757575\"");
  }
}

}  // namespace

std::string explanation_svg(const Episode& ep, const ExplanationResult& r, const FigureInfo& info) {
  const int shown = shown_step(r);
  const SubGraph sub = observation_subgraph(ep, shown);
  double gw = 0, gh = 0;
  const std::string graph_svg = scene_svg(ep.after[static_cast<size_t>(shown)], sub, &gw, &gh);
  const double gx = kTimelineWidth + 40;
  const double width = std::max(kMinWidth, gx + gw + kMargin);
  double y = 0;
  std::string body = header_svg(ep, r, info, width, &y);
  const double top = y + 24;
  double timeline_bottom = 0;
  body += timeline_svg(ep, r, top, &timeline_bottom);
  double hy = 0;
  body += scene_heading_svg(ep, shown, gx, width, top, &hy);
  const double graph_y = hy + 4;
  body +=
      "<g transform=\"translate(" + num(gx) + " " + num(graph_y) + ")\">\n" + graph_svg + "</g>\n";
  // The final text, wrapped beneath.
  y = std::max(timeline_bottom, graph_y + gh) + 34;
  body += "<line x1=\"" + num(kMargin) + "\" y1=\"" + num(y - 20) + "\" x2=\"" +
          num(width - kMargin) + "\" y2=\"" + num(y - 20) +
          "\" stroke=\"#cfd8dc\" stroke-width=\"1\"/>\n";
  Paragraphs para(width, y);
  final_text_svg(r, &para);
  body += para.body();
  const double height = para.y() + 10;
  std::string svg = "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
  svg += "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" + num(width) + "\" height=\"" +
         num(height) + "\" viewBox=\"0 0 " + num(width) + " " + num(height) + "\" font-family=\"" +
         kFont + "\">\n";
  svg += "<title>" + xml_escape(title_of(ep, r)) + "</title>\n" + kMarkers;
  svg += rect_el(0, 0, width, height, "fill=\"#ffffff\"");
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

// Panels that wrap rather than shrink, so that no text is clipped at any width: each has a basis
// and may grow; the scene keeps its drawn size and scrolls in its own box only where a window is
// narrower than it; so does the table. overflow-wrap lets a long file name break instead of
// widening the page.
const char* const kCss =
    "body{margin:16px;color:#212121;background:#fafafa;overflow-wrap:anywhere}\n"
    "header h1{font-size:20px;margin:0 0 4px}\n"
    ".meta{font-size:13px;color:#546e7a;margin:0 0 14px}\n"
    ".panels{display:flex;flex-wrap:wrap;gap:16px;align-items:flex-start}\n"
    ".panel{background:#fff;border:1px solid #e0e0e0;border-radius:6px;padding:12px;"
    "box-sizing:border-box;max-width:100%;min-width:0}\n"
    ".panel h2{font-size:15px;margin:0 0 10px}\n.panel h3{font-size:14px;margin:14px 0 6px}\n"
    ".plan{flex:1 1 320px}\n.scene{flex:0 1 auto;overflow-x:auto}\n"
    ".scene svg{display:block}\n.text{flex:1 1 420px;font-size:14px}\n"
    "ol.steps{list-style:none;margin:0;padding:0}\n"
    "ol.steps li{display:flex;gap:8px;align-items:baseline;padding:3px 6px;border-radius:4px;"
    "font-size:13px}\n"
    "ol.steps li svg{flex:none;align-self:center}\n"
    "ol.steps .k{flex:none;width:18px;text-align:right;font-size:11px;font-weight:bold;"
    "font-variant-numeric:tabular-nums}\n"
    "ol.steps .t{flex:none;font-family:DejaVu Sans Mono,monospace;font-size:11px;width:40px}\n"
    "ol.steps .x{flex:1 1 auto;min-width:0}\n.out{color:#9e9e9e}\n"
    "li.failure{background:#fdecea;font-weight:bold}\nli.shown{background:#e3f2fd}\n"
    ".tag{flex:none;font-size:11px;font-weight:bold;color:#1565c0}\n"
    "li.failure .tag{color:#c62828}\n"
    ".legend{font-size:11px;color:#546e7a;margin:8px 0 0}\n"
    ".final{font-size:16px;padding:8px;border-radius:6px}\n"
    ".ok{background:#e8f5e9;border:1px solid #a5d6a7}\n"
    ".none{background:#fdecea;border:1px solid #ef9a9a}\n"
    ".fallback{background:#fff3e0;border:1px solid #ffcc80}\n"
    ".warning{background:#ffebee;border:1px solid #e57373;color:#b71c1c;padding:8px;"
    "border-radius:6px;margin:0 0 14px;font-size:14px}\n"
    ".scroll{overflow-x:auto;max-width:100%}\n"
    "table{border-collapse:collapse;font-size:12px}\n"
    "td,th{border:1px solid #e0e0e0;padding:3px 5px;text-align:left;vertical-align:top;"
    "overflow-wrap:normal}\n"
    "th{background:#eceff1}\ntd.n{text-align:right;font-variant-numeric:tabular-nums}\n";

std::string marker_svg(const StepView& v) {
  return "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"14\" height=\"14\">" +
         marker_el(v, 7, 7) + "</svg>";
}

// The table of every classification with its probabilities and margin; a label below the
// margin is marked "?" and the mark explained under the table.
std::string classifications_html(const ExplanationResult& r) {
  std::string h =
      "<h3>Classifications</h3>\n<div class=\"scroll\">\n<table>\n<tr><th>phase</th><th>step"
      "</th><th>premise</th><th>label</th><th>P(⊥)</th><th>P(⊨)</th><th>P(⊭)</th>"
      "<th>margin</th></tr>\n";
  char buf[32];
  bool uncertain = false;
  bool rules = false;
  for (const auto& c : r.checks) {
    for (const auto& k : c.composition.classified) {
      const double margin = label_margin(k.result);
      const bool below = margin < r.min_margin;
      uncertain = uncertain || below;
      h += "<tr><td>" + xml_escape(to_string(c.phase)) + "</td><td>" + std::to_string(c.step) +
           "</td><td title=\"" + xml_escape(k.premise) + "\">" + html_name(k.premise_name) +
           "</td><td>" + coherence_symbol(k.result.label) + (below ? "?" : "");
      if (k.result.source == LabelSource::kRules) {
        // A rule label has no probabilities: the rule that decided stands in their place.
        rules = true;
        h += " rules</td><td colspan=\"4\">" + xml_escape(k.result.rule_reason) + "</td></tr>\n";
        continue;
      }
      h += "</td>";
      for (double p : k.result.probs) {
        std::snprintf(buf, sizeof buf, "%.3f", p);
        h += "<td class=\"n\">" + std::string(buf) + "</td>";
      }
      std::snprintf(buf, sizeof buf, "%.3f", margin);
      h += "<td class=\"n\">" + std::string(buf) + "</td></tr>\n";
    }
  }
  h += "</table>\n</div>\n";
  if (rules) {
    h += "<p class=\"legend\">rules after a label: the rule checker labelled the pair "
         "(--rules-first), for the reason given in place of the probabilities</p>\n";
  }
  if (uncertain) {
    h += "<p class=\"legend\">? after a label: uncertain, the margin between its top two "
         "probabilities was below " +
         threshold_text(r.min_margin) + " (--min-margin)</p>\n";
  }
  return h;
}

}  // namespace

std::string explanation_html(const Episode& ep,
                             const ExplanationResult& r,
                             const FigureInfo& info) {
  auto e = [](const std::string& s) { return xml_escape(s); };
  const int shown = shown_step(r);
  const int n = static_cast<int>(ep.plan.size());
  std::string h = "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\"/>\n";
  h += "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\"/>\n";
  h += "<title>cohex explanation: " + e(ep.task) +
       "</title>\n<style>\nbody{font-family:" + std::string(kFont) + "}\n" + kCss +
       "</style>\n</head>\n<body>\n";
  h += "<header>\n<h1>" + e(title_of(ep, r)) + "</h1>\n<p class=\"meta\">" + e(meta_of(ep, info)) +
       "</p>\n";
  if (!info.warning.empty()) {
    h += "<p class=\"warning\"><b>Warning</b>: " + e(info.warning) + "</p>\n";
  }
  h += "</header>\n<div class=\"panels\">\n";
  // The plan.
  h += "<section class=\"panel plan\">\n<h2>" + plan_heading(r, n, false) +
       "</h2>\n<ol class=\"steps\">\n";
  for (int k = 0; k < n; ++k) {
    const StepView v = step_view(ep, r, k);
    std::string cls = v.failure ? "failure" : v.shown ? "shown" : "";
    h += "<li" + (cls.empty() ? "" : " class=\"" + cls + "\"") + ">" + "<span class=\"k" +
         (v.in_plan ? "" : " out") + "\">" + std::to_string(k) + "</span>" + marker_svg(v) +
         "<span class=\"t" + (v.in_plan ? "" : " out") + "\">" + e(v.time) +
         "</span><span class=\"x" + (v.in_plan ? "" : " out") + "\">" +
         e(ep.plan[static_cast<size_t>(k)].text) + "</span>" +
         (v.tag.empty() ? "" : "<span class=\"tag\">" + e(v.tag) + "</span>") + "</li>\n";
  }
  h += "</ol>\n<p class=\"legend\">number: the step, as in “failure step N” · square: key frame "
       "(the scene graph changed) · circle: no "
       "change · red: failed · hollow: not executed · grey: not in the plan shown</p>\n"
       "</section>\n";
  // The scene sub-graph, at its drawn size.
  double gw = 0, gh = 0;
  const std::string graph =
      scene_svg(ep.after[static_cast<size_t>(shown)], observation_subgraph(ep, shown), &gw, &gh);
  h += "<section class=\"panel scene\">\n<h2>Scene sub-graph E<sup>O</sup><sub>" +
       std::to_string(shown) + "</sub>" + e(scene_rest(ep, shown)) + "</h2>\n";
  h += "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" + num(gw) + "\" height=\"" + num(gh) +
       "\" viewBox=\"0 0 " + num(gw) + " " + num(gh) + "\" font-family=\"" + kFont + "\">\n" +
       kMarkers + graph + "</svg>\n</section>\n";
  // The text and the classifications.
  h += "<section class=\"panel text\">\n<h2>Textual explanation</h2>\n";
  h += "<p><b>Given</b> (" + e(base_verdict(r)) + " at the failure step " +
       std::to_string(r.failure_step) + "; " + e(resolution_words(r)) + "):<br/>" + e(r.base_text) +
       "</p>\n";
  if (r.template_text) h += "<p><b>Template</b>: " + e(*r.template_text) + "</p>\n";
  if (r.refined && r.refined->coherent) {
    h += "<div class=\"final ok\"><b>Presented</b> (⊨, " + e(to_string(r.refined->graphic)) +
         " at step " + std::to_string(r.refined->step) + ", " + e(to_string(r.refined->how)) +
         "):<br/>" + e(r.refined->text) + "</div>\n";
  } else if (r.refined) {
    h += "<div class=\"final fallback\"><b>Presented as the fallback</b> (the template, filled "
         "from the execution record; the classifier says " +
         e(refined_verdict(r)) + "):<br/>" + e(r.refined->text) +
         "</div>\n<p>No coherent explanation found: " + e(r.reason) + "</p>\n";
  } else {
    h += "<div class=\"final none\"><b>No coherent explanation found</b>: " + e(r.reason) +
         "</div>\n";
  }
  std::string searched;
  for (int s : r.searched) searched += (searched.empty() ? "" : ", ") + std::to_string(s);
  h += "<p>Key-frame search: " + (searched.empty() ? std::string("none") : "steps " + searched) +
       " · classifications: " + std::to_string(r.classifications) + "</p>\n";
  h += classifications_html(r);
  h += "</section>\n</div>\n</body>\n</html>\n";
  return h;
}

}  // namespace cohex::explain
