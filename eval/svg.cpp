#include "eval/svg.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <string_view>

namespace cohex::eval {

namespace {

constexpr const char* kFont = "DejaVu Sans, Arial, Helvetica, sans-serif";
constexpr std::array<const char*, kNumCoherence> kClassLabels = {"⊥ (C)", "⊨ (E)", "⊭ (N)"};

std::string text(
    double x, double y, const std::string& content, int size, const std::string& extra = "") {
  return fmt::format("<text x=\"{:.1f}\" y=\"{:.1f}\" font-size=\"{}\" {}>{}</text>\n", x, y, size,
                     extra, xml_escape(content));
}

// Linear blend between two RGB colours, t in [0, 1].
std::string blend(std::array<int, 3> from, std::array<int, 3> to, double t) {
  t = std::clamp(t, 0.0, 1.0);
  std::array<int, 3> c;
  for (int i = 0; i < 3; ++i) c[i] = static_cast<int>(from[i] + (to[i] - from[i]) * t + 0.5);
  return fmt::format("#{:02x}{:02x}{:02x}", c[0], c[1], c[2]);
}

// DejaVu Sans advance widths in em, rounded up, by ASCII character class.
double ascii_advance(char c) {
  if (c == ' ') return 0.33;
  if (std::string_view("il|!.,:;'`j").find(c) != std::string_view::npos) return 0.34;
  if (std::string_view("()[]{}-/\\tfr\"").find(c) != std::string_view::npos) return 0.48;
  if (c == 'm' || c == 'w' || c == 'M' || c == 'W' || c == '%' || c == '@') return 1.02;
  if (c >= 'A' && c <= 'Z') return 0.8;
  if (std::string_view("=+<>~#&").find(c) != std::string_view::npos) return 0.86;
  return 0.66;  // other lower-case letters (0.52-0.64), digits (0.64), _ ? * ^
}

}  // namespace

double text_width(const std::string& text, double font_size, bool bold) {
  double em = 0.0;
  for (size_t i = 0; i < text.size(); ++i) {
    const auto c = static_cast<unsigned char>(text[i]);
    if (c < 0x80) {
      em += ascii_advance(static_cast<char>(c));
    } else if ((c & 0xC0) != 0x80) {
      em += 1.0;  // the first byte of a code point beyond ASCII: ⊥, ⊨, ±, —, ·
    }
  }
  return em * font_size * (bold ? 1.15 : 1.0);
}

std::string svg_open(int width, int height) {
  return fmt::format(
      "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
      "<svg xmlns=\"http://www.w3.org/2000/svg\" version=\"1.1\" width=\"{0}\" height=\"{1}\" "
      "viewBox=\"0 0 {0} {1}\" font-family=\"{2}\">\n"
      "<rect x=\"0\" y=\"0\" width=\"{0}\" height=\"{1}\" fill=\"#ffffff\"/>\n",
      width, height, kFont);
}

std::string xml_escape(const std::string& s) {
  std::string out;
  out.reserve(s.size());
  for (char ch : s) {
    switch (ch) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&apos;";
        break;
      default:
        // Control characters other than tab/newline are not allowed in XML 1.0.
        if (static_cast<unsigned char>(ch) < 0x20 && ch != '\t' && ch != '\n') {
          out += ' ';
        } else {
          out += ch;
        }
    }
  }
  return out;
}

std::string confusion_svg(const Metrics& m, const std::string& title) {
  constexpr int kCell = 96;
  constexpr int kLeft = 150;
  constexpr int kTop = 100;
  constexpr int kHeight = kTop + kNumCoherence * kCell + 70;
  const std::string summary =
      fmt::format("n = {} · accuracy {:.3f} · macro-F1 {:.3f}", m.n, m.accuracy, m.macro_f1);
  constexpr const char* kShadeNote = "shade = share of the gold row (recall on the diagonal)";
  // As wide as the matrix needs, or its title and the lines under it, whichever is wider.
  const int width = static_cast<int>(std::ceil(
      std::max({kLeft + kNumCoherence * kCell + 40.0, text_width(title, 16, true) + 24,
                kLeft + std::max(text_width(summary, 13), text_width(kShadeNote, 11)) + 12})));
  std::string svg = svg_open(width, kHeight);
  svg += text(width / 2.0, 28, title, 16, "text-anchor=\"middle\" font-weight=\"bold\"");
  // Axis titles: predicted along the top, gold down the left side.
  svg += text(kLeft + kNumCoherence * kCell / 2.0, 60, "Predicted", 14,
              "text-anchor=\"middle\" font-weight=\"bold\"");
  double gold_y = kTop + kNumCoherence * kCell / 2.0;
  svg += text(30, gold_y, "Gold", 14,
              fmt::format("text-anchor=\"middle\" font-weight=\"bold\" "
                          "transform=\"rotate(-90 30 {:.1f})\"",
                          gold_y));
  for (int k = 0; k < kNumCoherence; ++k) {
    svg += text(kLeft + k * kCell + kCell / 2.0, kTop - 12, kClassLabels[k], 14,
                "text-anchor=\"middle\"");
    svg += text(kLeft - 12, kTop + k * kCell + kCell / 2.0 + 5, kClassLabels[k], 14,
                "text-anchor=\"end\"");
  }
  for (int g = 0; g < kNumCoherence; ++g) {
    long long row_total = 0;
    for (long long v : m.confusion[g]) row_total += v;
    for (int p = 0; p < kNumCoherence; ++p) {
      long long count = m.confusion[g][p];
      double share = row_total == 0 ? 0.0 : static_cast<double>(count) / row_total;
      double x = kLeft + p * kCell;
      double y = kTop + g * kCell;
      svg += fmt::format(
          "<rect x=\"{:.1f}\" y=\"{:.1f}\" width=\"{}\" height=\"{}\" fill=\"{}\" "
          "stroke=\"#ffffff\" stroke-width=\"2\"><title>gold {} predicted {}: {}</title></rect>\n",
          x, y, kCell, kCell, blend({247, 251, 255}, {8, 48, 107}, share), kClassLabels[g],
          kClassLabels[p], count);
      std::string ink = share > 0.5 ? "#ffffff" : "#1a1a1a";
      svg += text(x + kCell / 2.0, y + kCell / 2.0 + 4, std::to_string(count), 22,
                  "text-anchor=\"middle\" font-weight=\"bold\" fill=\"" + ink + "\"");
      svg += text(x + kCell / 2.0, y + kCell / 2.0 + 24, fmt::format("{:.1f}%", 100.0 * share), 12,
                  "text-anchor=\"middle\" fill=\"" + ink + "\"");
    }
  }
  svg += text(kLeft, kTop + kNumCoherence * kCell + 28, summary, 13);
  svg += text(kLeft, kTop + kNumCoherence * kCell + 48, kShadeNote, 11, "fill=\"#555555\"");
  svg += "</svg>\n";
  return svg;
}

std::string f1_svg(const Metrics& m,
                   const std::string& system_name,
                   const PaperRow* reference,
                   const std::string& reference_name,
                   const std::string& title,
                   const std::string& note) {
  constexpr int kBaseWidth = 640;  // the chart's own width; a long note widens the canvas
  constexpr double kNoteSize = 11;
  constexpr int kHeight = 420;
  constexpr double kPlotLeft = 70, kPlotRight = 610, kPlotTop = 110, kPlotBottom = 350;
  constexpr const char* kOursColour = "#2b6cb0";
  constexpr const char* kPaperColour = "#dd6b20";
  const std::array<const char*, 4> groups = {"⊥ (C)", "⊨ (E)", "⊭ (N)", "macro-F1"};
  std::array<double, 4> ours = {m.per_class[0].f1, m.per_class[1].f1, m.per_class[2].f1,
                                m.macro_f1};
  std::array<double, 4> paper{};
  if (reference != nullptr) {
    paper = {reference->f1[0], reference->f1[1], reference->f1[2], reference->macro_f1};
  }
  auto y_of = [&](double v) {
    return kPlotBottom - std::clamp(v, 0.0, 1.0) * (kPlotBottom - kPlotTop);
  };

  const double note_width = note.empty() ? 0.0 : kPlotLeft + text_width(note, kNoteSize) + 10;
  const int width = std::max(kBaseWidth, static_cast<int>(std::ceil(note_width)));
  std::string svg = svg_open(width, kHeight);
  svg += text(kBaseWidth / 2.0, 28, title, 16, "text-anchor=\"middle\" font-weight=\"bold\"");
  // Legend, one entry per line so that long system names fit.
  svg += fmt::format("<rect x=\"{}\" y=\"44\" width=\"14\" height=\"14\" fill=\"{}\"/>\n",
                     kPlotLeft, kOursColour);
  svg += text(kPlotLeft + 20, 56, system_name + " (this run)", 13);
  if (reference != nullptr) {
    svg += fmt::format("<rect x=\"{}\" y=\"66\" width=\"14\" height=\"14\" fill=\"{}\"/>\n",
                       kPlotLeft, kPaperColour);
    svg += text(kPlotLeft + 20, 78, reference_name, 13);
  }
  // Y axis with grid lines every 0.2.
  for (int i = 0; i <= 5; ++i) {
    double v = i * 0.2;
    double y = y_of(v);
    svg += fmt::format(
        "<line x1=\"{:.1f}\" y1=\"{:.1f}\" x2=\"{:.1f}\" y2=\"{:.1f}\" stroke=\"#dddddd\"/>\n",
        kPlotLeft, y, kPlotRight, y);
    svg += text(kPlotLeft - 8, y + 4, fmt::format("{:.1f}", v), 12, "text-anchor=\"end\"");
  }
  double axis_y = (kPlotTop + kPlotBottom) / 2.0;
  svg += text(22, axis_y, "F1", 14,
              fmt::format("text-anchor=\"middle\" font-weight=\"bold\" "
                          "transform=\"rotate(-90 22 {:.1f})\"",
                          axis_y));
  svg += fmt::format(
      "<line x1=\"{0:.1f}\" y1=\"{1:.1f}\" x2=\"{2:.1f}\" y2=\"{1:.1f}\" stroke=\"#333333\"/>\n",
      kPlotLeft, kPlotBottom, kPlotRight);

  const double group_width = (kPlotRight - kPlotLeft) / groups.size();
  const double bar_width = 44;
  for (size_t g = 0; g < groups.size(); ++g) {
    double centre = kPlotLeft + (g + 0.5) * group_width;
    auto bar = [&](double x, double v, const char* colour, const std::string& who) {
      double y = y_of(v);
      svg += fmt::format(
          "<rect x=\"{:.1f}\" y=\"{:.1f}\" width=\"{:.1f}\" height=\"{:.1f}\" fill=\"{}\">"
          "<title>{} {}: {:.3f}</title></rect>\n",
          x, y, bar_width, kPlotBottom - y, colour, xml_escape(who), groups[g], v);
      svg += text(x + bar_width / 2, y - 5, fmt::format("{:.2f}", v), 12, "text-anchor=\"middle\"");
    };
    if (reference != nullptr) {
      bar(centre - bar_width - 2, ours[g], kOursColour, system_name);
      bar(centre + 2, paper[g], kPaperColour, reference_name);
    } else {
      bar(centre - bar_width / 2, ours[g], kOursColour, system_name);
    }
    svg += text(centre, kPlotBottom + 22, groups[g], 14, "text-anchor=\"middle\"");
  }
  svg += text(kPlotLeft, kHeight - 22, fmt::format("n = {}", m.n), 12, "fill=\"#555555\"");
  if (!note.empty()) svg += text(kPlotLeft, kHeight - 6, note, kNoteSize, "fill=\"#555555\"");
  if (reference != nullptr) {
    svg += text(kPlotRight, kHeight - 22, std::string("paper: ") + kPaperCitation, 11,
                "text-anchor=\"end\" fill=\"#555555\"");
  }
  svg += "</svg>\n";
  return svg;
}

}  // namespace cohex::eval
