// The report's charts: learning curves with seeds overlaid, per-class and
// per-family F1 bars across systems, and confusion matrices (eval/svg.h's, pooled over seeds).
// Plain SVG 1.1 documents, so that the same text is a standalone file and, inlined, part of the
// page; no scripts or external resources.

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "eval/metrics.h"
#include "eval/svg.h"
#include "pipeline/aggregate.h"
#include "pipeline/html_report.h"

namespace cohex::pipeline {

namespace {

// Tableau 10: distinguishable, and readable on white; systems and seeds cycle through it.
constexpr const char* kPalette[] = {"#4e79a7", "#f28e2b", "#e15759", "#76b7b2", "#59a14f",
                                    "#edc948", "#b07aa1", "#ff9da7", "#9c755f", "#bab0ac"};
constexpr size_t kPaletteSize = sizeof(kPalette) / sizeof(kPalette[0]);

std::string colour(size_t i) { return kPalette[i % kPaletteSize]; }

std::string text(double x, double y, const std::string& s, int size, const std::string& extra) {
  return fmt::format("<text x=\"{:.1f}\" y=\"{:.1f}\" font-size=\"{}\" {}>{}</text>\n", x, y, size,
                     extra, eval::xml_escape(s));
}

// A tick label: few digits, scientific for learning rates.
std::string tick(double v) {
  if (v != 0.0 && (std::fabs(v) < 1e-2 || std::fabs(v) >= 1e5)) return fmt::format("{:.1e}", v);
  return fmt::format("{:.3g}", v);
}

struct Series {
  std::string name;
  std::string colour;
  std::vector<CurvePoint> points;
  std::string attrs = "stroke-width=\"1.5\"";  // the line's further attributes
};

// One line chart panel at (x0, y0) of size w × h: axes, four ticks per axis, one polyline per
// series (a single point is drawn as a dot, so that a one-validation run still shows).
std::string line_panel(double x0,
                       double y0,
                       double w,
                       double h,
                       const std::string& title,
                       const std::vector<Series>& series) {
  const double left = x0 + 62, right = x0 + w - 12, top = y0 + 30, bottom = y0 + h - 34;
  double xmin = 1e300, xmax = -1e300, ymin = 1e300, ymax = -1e300;
  for (const Series& s : series) {
    for (const CurvePoint& p : s.points) {
      xmin = std::min(xmin, p.step);
      xmax = std::max(xmax, p.step);
      ymin = std::min(ymin, p.value);
      ymax = std::max(ymax, p.value);
    }
  }
  std::string svg =
      text(x0 + w / 2, y0 + 18, title, 13, "text-anchor=\"middle\" font-weight=\"bold\"");
  svg += fmt::format(
      "<rect x=\"{:.1f}\" y=\"{:.1f}\" width=\"{:.1f}\" height=\"{:.1f}\" fill=\"none\" "
      "stroke=\"#999999\"/>\n",
      left, top, right - left, bottom - top);
  if (xmin > xmax) {
    return svg + text((left + right) / 2, (top + bottom) / 2, "no data", 12,
                      "text-anchor=\"middle\" fill=\"#777777\"");
  }
  if (xmax == xmin) xmax = xmin + 1;
  // A flat series (its smoothed copy may differ from it by rounding) gets a range of its own:
  // on a range of a few ulps the ticks would fall onto each other.
  if (ymax - ymin <= 1e-9 * std::max(std::fabs(ymin), std::fabs(ymax))) {
    ymax += std::max(std::fabs(ymax) * 0.05, 1e-9);
    ymin -= std::max(std::fabs(ymin) * 0.05, 1e-9);
  }
  auto px = [&](double x) { return left + (x - xmin) / (xmax - xmin) * (right - left); };
  auto py = [&](double y) { return bottom - (y - ymin) / (ymax - ymin) * (bottom - top); };
  for (int k = 0; k <= 4; ++k) {
    const double yv = ymin + (ymax - ymin) * k / 4.0;
    const double xv = xmin + (xmax - xmin) * k / 4.0;
    svg += fmt::format(
        "<line x1=\"{0:.1f}\" y1=\"{1:.1f}\" x2=\"{2:.1f}\" y2=\"{1:.1f}\" stroke=\"#eeeeee\"/>\n",
        left, py(yv), right);
    svg += text(left - 4, py(yv) + 4, tick(yv), 10, "text-anchor=\"end\" fill=\"#444444\"");
    // Low enough that the first step's label clears the lowest y tick label beside it.
    svg += text(px(xv), bottom + 16, tick(xmax - xmin >= 4 ? std::round(xv) : xv), 10,
                "text-anchor=\"middle\" fill=\"#444444\"");
  }
  svg +=
      text((left + right) / 2, bottom + 30, "step", 10, "text-anchor=\"middle\" fill=\"#444444\"");
  for (const Series& s : series) {
    if (s.points.size() == 1) {
      svg += fmt::format("<circle cx=\"{:.1f}\" cy=\"{:.1f}\" r=\"3\" fill=\"{}\"/>\n",
                         px(s.points[0].step), py(s.points[0].value), s.colour);
      continue;
    }
    std::string pts;
    for (const CurvePoint& p : s.points)
      pts += fmt::format("{:.1f},{:.1f} ", px(p.step), py(p.value));
    if (!pts.empty()) pts.pop_back();
    svg += fmt::format(
        "<polyline points=\"{}\" fill=\"none\" stroke=\"{}\" {}><title>{}</title></polyline>\n",
        pts, s.colour, s.attrs, eval::xml_escape(s.name));
  }
  return svg;
}

constexpr double kLegendRow = 18;  // px from one legend row's baseline to the next

// A legend of colour swatches and names, the first row's baseline at y: each entry as wide as
// its name (eval::text_width), as many a row as fit in `width`, the rest wrapped onto further
// rows, so that no name runs into the next entry whatever its length.
struct Legend {
  std::string svg;
  int rows = 0;
};

Legend legend(double x, double y, double width, const std::vector<std::string>& names) {
  constexpr double kSwatch = 12, kGap = 4, kSpacing = 18, kFont = 11;
  Legend out;
  double lx = x;
  for (size_t i = 0; i < names.size(); ++i) {
    const double w = kSwatch + kGap + eval::text_width(names[i], kFont);
    if (out.rows == 0 || (lx > x && lx + w > x + width)) {
      lx = x;
      ++out.rows;
    }
    const double ly = y + (out.rows - 1) * kLegendRow;
    out.svg +=
        fmt::format("<rect x=\"{:.1f}\" y=\"{:.1f}\" width=\"{}\" height=\"{}\" fill=\"{}\"/>\n",
                    lx, ly - 10, kSwatch, kSwatch, colour(i));
    out.svg += text(lx + kSwatch + kGap, ly, names[i], kFont, "");
    lx += w + kSpacing;
  }
  return out;
}

// Three panels side by side: training loss, validation macro-F1 and learning rate per step, one
// line per seed.
std::string curves_svg(const ReportSystem& s, const std::string& experiment) {
  constexpr int kPanelW = 330, kPanelH = 240;
  std::vector<Series> loss, f1, lr;
  std::vector<std::string> names;
  for (size_t i = 0; i < s.runs.size(); ++i) {
    const ReportRun& r = s.runs[i];
    const std::string name = fmt::format("seed {}", r.seed);
    names.push_back(name);
    loss.push_back({name, colour(i), r.loss});
    f1.push_back({name, colour(i), r.val_f1});
    lr.push_back({name, colour(i), r.lr});
  }
  const std::string title = fmt::format("{} — {}: learning curves", experiment, s.name);
  const int width =
      static_cast<int>(std::ceil(std::max(3.0 * kPanelW, eval::text_width(title, 15, true) + 20)));
  const Legend key = legend(62, kPanelH + 56, width - 74, names);
  std::string svg = eval::svg_open(width, static_cast<int>(kPanelH + 56 + kLegendRow * key.rows));
  svg += text(10, 20, title, 15, "font-weight=\"bold\"");
  svg += line_panel(0, 28, kPanelW, kPanelH, "training loss", loss);
  svg += line_panel(kPanelW, 28, kPanelW, kPanelH, "validation macro-F1", f1);
  svg += line_panel(2 * kPanelW, 28, kPanelW, kPanelH, "learning rate", lr);
  return svg + key.svg + "</svg>\n";
}

// Grouped bars: one group per `groups` label, one bar per system (mean over seeds) with its
// standard deviation as a whisker and the value above it.
std::string bars_svg(const std::string& title,
                     const std::vector<std::string>& groups,
                     const std::vector<std::string>& systems,
                     const std::vector<std::vector<MeanStd>>& values) {  // [system][group]
  constexpr int kGroupFont = 11, kValueFont = 9;
  const double bar = std::clamp(220.0 / std::max<size_t>(1, systems.size()), 8.0, 36.0);
  // A group is as wide as its bars or its label, whichever is wider, so labels never meet.
  double label_w = 0;
  for (const std::string& g : groups) label_w = std::max(label_w, eval::text_width(g, kGroupFont));
  const double bars_w = bar * static_cast<double>(systems.size());
  const double group_w = std::max(bars_w + 24, label_w + 12);
  // The first group's label must not reach back under the y axis's tick labels.
  const double pad = std::max(12.0, label_w / 2 - bars_w / 2 + 4);
  const double left = 56, top = 50, plot_h = 240;
  const int width = static_cast<int>(std::ceil(std::max(
      {640.0, left + pad + group_w * groups.size() + 8, eval::text_width(title, 15, true) + 20})));
  const double bottom = top + plot_h;
  const Legend key = legend(left, bottom + 44, width - left - 10, systems);
  const int height = static_cast<int>(bottom + 52 + kLegendRow * key.rows);
  // A bar carries its value only where the number fits over it.
  const bool values_fit = bar - 2 >= eval::text_width("0.00", kValueFont) + 1;
  auto y_of = [&](double v) { return bottom - std::clamp(v, 0.0, 1.0) * plot_h; };
  std::string svg = eval::svg_open(width, height);
  svg += text(10, 24, title, 15, "font-weight=\"bold\"");
  for (int k = 0; k <= 4; ++k) {
    const double v = k / 4.0;
    svg += fmt::format(
        "<line x1=\"{0:.1f}\" y1=\"{1:.1f}\" x2=\"{2:.1f}\" y2=\"{1:.1f}\" stroke=\"#e5e5e5\"/>\n",
        left, y_of(v), width - 10.0);
    svg += text(left - 6, y_of(v) + 4, fmt::format("{:.2f}", v), 10, "text-anchor=\"end\"");
  }
  for (size_t g = 0; g < groups.size(); ++g) {
    const double gx = left + pad + g * group_w;
    for (size_t s = 0; s < systems.size(); ++s) {
      const MeanStd& m = values[s][g];
      const double x = gx + s * bar;
      svg += fmt::format(
          "<rect x=\"{:.1f}\" y=\"{:.1f}\" width=\"{:.1f}\" height=\"{:.1f}\" fill=\"{}\">"
          "<title>{} {}: {:.3f} ± {:.3f}</title></rect>\n",
          x, y_of(m.mean), bar - 2, bottom - y_of(m.mean), colour(s), eval::xml_escape(systems[s]),
          eval::xml_escape(groups[g]), m.mean, m.std);
      if (m.std > 0) {
        svg += fmt::format(
            "<line x1=\"{0:.1f}\" y1=\"{1:.1f}\" x2=\"{0:.1f}\" y2=\"{2:.1f}\" "
            "stroke=\"#222222\"/>\n",
            x + (bar - 2) / 2, y_of(m.mean - m.std), y_of(m.mean + m.std));
      }
      if (values_fit) {
        svg += text(x + (bar - 2) / 2, y_of(m.mean + m.std) - 3, fmt::format("{:.2f}", m.mean),
                    kValueFont, "text-anchor=\"middle\"");
      }
    }
    svg += text(gx + bars_w / 2, bottom + 16, groups[g], kGroupFont, "text-anchor=\"middle\"");
  }
  svg += fmt::format(
      "<line x1=\"{0:.1f}\" y1=\"{1:.1f}\" x2=\"{2:.1f}\" y2=\"{1:.1f}\" stroke=\"#444444\"/>\n",
      left, bottom, width - 10.0);
  return svg + key.svg + "</svg>\n";
}

// Where a training log's scalar goes on the page: throughput apart from the optimisation's own
// numbers, validation metrics apart from both.
std::string scalar_section(const std::string& name) {
  if (name.rfind("val/", 0) == 0) return "validation";
  const bool rate = name.size() > 6 && name.compare(name.size() - 6, 6, "_per_s") == 0;
  return rate || name == "train/allreduce_s" ? "throughput" : "training";
}

// One scalar as TensorBoard's scalars page draws it: the raw values faint, their smoothed curve
// over them. The page's script recomputes the smoothed line from the raw one (class "raw" and
// "smooth" in one group), which the axes' linear scale allows: an average of positions is the
// position of the average.
std::string scalar_svg(const ScalarSeries& s, const std::string& colour_of) {
  constexpr int kW = 420, kH = 260;
  const std::vector<Series> series = {
      {s.name + " (raw)", colour_of, s.points,
       "class=\"raw\" stroke-width=\"1\" stroke-opacity=\"0.3\""},
      {s.name + fmt::format(" (smoothed {:.2f})", kDefaultSmoothing), colour_of,
       ema_smoothed(s.points, kDefaultSmoothing), "class=\"smooth\" stroke-width=\"2\""}};
  std::string svg = eval::svg_open(kW, kH);
  svg += fmt::format("<g class=\"scalar\" data-series=\"{}\" data-points=\"{}\">\n",
                     eval::xml_escape(s.name), s.points.size());
  svg += line_panel(0, 0, kW, kH, s.name, series);
  return svg + "</g>\n</svg>\n";
}

std::vector<ReportChart> training_charts(const ReportExperiment& e, const std::string& prefix) {
  std::vector<ReportChart> charts;
  for (const ReportSystem& sys : e.systems) {
    for (const ReportRun& r : sys.runs) {
      for (const char* section : {"training", "validation", "throughput"}) {
        for (size_t i = 0; i < r.scalars.size(); ++i) {
          const ScalarSeries& s = r.scalars[i];
          if (scalar_section(s.name) != section) continue;
          charts.push_back({fmt::format("{}-{}.svg", prefix, file_slug(s.name)), section,
                            fmt::format("{} per step ({} points), smoothed; raw values faint",
                                        s.name, s.points.size()),
                            scalar_svg(s, colour(i))});
        }
      }
    }
  }
  return charts;
}

std::vector<const ReportSystem*> charted_systems(const ReportExperiment& e) {
  std::vector<const ReportSystem*> out;
  for (const ReportSystem& s : e.systems) {
    if (!s.skipped && !s.runs.empty()) out.push_back(&s);
  }
  return out;
}

MeanStd over_runs(const ReportSystem& s, const std::string& subset, int cls) {
  std::vector<double> v;
  for (const ReportRun& r : s.runs) {
    if (!r.eval.has_subset(subset)) continue;
    const eval::Metrics& m = r.eval.subset(subset);
    v.push_back(cls < 0 ? m.macro_f1 : m.per_class[cls].f1);
  }
  return mean_std(v);
}

}  // namespace

std::string file_slug(const std::string& name, const std::string& empty) {
  std::string out;
  for (unsigned char c : name) {
    if (std::isalnum(c)) {
      out += static_cast<char>(std::tolower(c));
    } else if (!out.empty() && out.back() != '-') {
      out += '-';
    }
  }
  while (!out.empty() && out.back() == '-') out.pop_back();
  return out.empty() ? empty : out;
}

std::vector<CurvePoint> ema_smoothed(const std::vector<CurvePoint>& raw, double weight) {
  std::vector<CurvePoint> out;
  double last = 0.0;
  for (size_t k = 0; k < raw.size(); ++k) {
    last = last * weight + (1.0 - weight) * raw[k].value;
    const double debias = 1.0 - std::pow(weight, static_cast<double>(k + 1));
    out.push_back({raw[k].step, debias > 0 ? last / debias : raw[k].value});
  }
  return out;
}

std::vector<ReportChart> report_charts(const ReportExperiment& e, size_t index) {
  const std::string prefix = fmt::format("{}-{}", index + 1, file_slug(e.name));
  if (e.kind == ReportKind::kTraining) return training_charts(e, prefix);
  std::vector<ReportChart> charts;
  const std::vector<const ReportSystem*> systems = charted_systems(e);
  for (const ReportSystem* s : systems) {
    bool trained = false;
    for (const ReportRun& r : s->runs) trained |= !r.loss.empty() || !r.val_f1.empty();
    if (!trained) continue;
    charts.push_back({fmt::format("{}-curves-{}.svg", prefix, file_slug(s->name)), "curves",
                      fmt::format("{}: training loss, validation macro-F1 and learning rate per "
                                  "step (train_log.jsonl), one line per seed",
                                  s->name),
                      curves_svg(*s, e.name)});
  }
  std::vector<std::string> names;
  for (const ReportSystem* s : systems) names.push_back(s->name);
  if (!systems.empty()) {
    std::vector<std::vector<MeanStd>> v;
    for (const ReportSystem* s : systems) {
      v.push_back({over_runs(*s, "all", 0), over_runs(*s, "all", 1), over_runs(*s, "all", 2),
                   over_runs(*s, "all", -1)});
    }
    charts.push_back(
        {prefix + "-f1-per-class.svg", "classes",
         "F1 per class and macro-F1 on all test pairs (Table I), mean over seeds, whisker ± sd",
         bars_svg(e.name + ": F1 per class (all test pairs)",
                  {"⊥ (C)", "⊨ (E)", "⊭ (N)", "macro-F1"}, names, v)});
    std::vector<std::string> families;
    for (const std::string& n : systems.front()->runs.front().eval.subset_names()) {
      if (n.rfind(eval::kFamilySubsetPrefix, 0) == 0) families.push_back(n);
    }
    if (!families.empty()) {
      std::vector<std::string> labels;
      for (const std::string& f : families) {
        labels.push_back(f.substr(std::string(eval::kFamilySubsetPrefix).size()));
      }
      std::vector<std::vector<MeanStd>> fv;
      for (const ReportSystem* s : systems) {
        fv.emplace_back();
        for (const std::string& f : families) fv.back().push_back(over_runs(*s, f, -1));
      }
      charts.push_back({prefix + "-f1-per-family.svg", "families",
                        "macro-F1 of the counterfactual test pairs per failure family, mean over "
                        "seeds, whisker ± sd",
                        bars_svg(e.name + ": macro-F1 per failure family", labels, names, fv)});
    }
  }
  std::vector<Coherence> gold;
  for (const ReportPair& p : e.test)
    gold.push_back(parse_coherence(p.pair.label).value_or(Coherence::kN));
  for (const ReportSystem* s : systems) {
    // Seeds pooled: every run's predictions against the same gold labels, summed counts.
    std::vector<Coherence> g, p;
    for (const ReportRun& r : s->runs) {
      g.insert(g.end(), gold.begin(), gold.end());
      p.insert(p.end(), r.predicted.begin(), r.predicted.end());
    }
    const std::string title =
        s->runs.size() > 1 ? fmt::format("{} ({} seeds pooled)", s->name, s->runs.size()) : s->name;
    charts.push_back({fmt::format("{}-confusion-{}.svg", prefix, file_slug(s->name)), "confusion",
                      s->name + ": confusion matrix on all test pairs",
                      eval::confusion_svg(eval::compute_metrics(g, p), title)});
  }
  return charts;
}

}  // namespace cohex::pipeline
