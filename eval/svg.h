#pragma once
// Standalone SVG charts of one evaluation subset: the confusion matrix as a heat map and the
// per-class F1 as bars beside the paper's. Plain SVG 1.1, no scripts, no external resources, so
// that a browser, an image viewer or a Markdown renderer shows them as they are.

#include <string>

#include "eval/metrics.h"
#include "eval/paper_numbers.h"

namespace cohex::eval {

/// Escapes &, <, >, " and ' for XML text and attribute values.
std::string xml_escape(const std::string& text);

/// The start of a standalone SVG document of `width` × `height` px: XML prolog, <svg> with
/// viewBox and cohex's chart font, and a white background (the charts' one opening).
std::string svg_open(int width, int height);

/// A safe upper bound of the width in px of `text` (UTF-8) set in the charts' font (DejaVu Sans,
/// the widest of its fallbacks) at `font_size` px, bold when `bold`: per-character advance widths
/// rounded up, every non-ASCII character a full em. Charts lay out legends and labels with it so
/// that no text runs into another or past the chart's edge.
double text_width(const std::string& text, double font_size, bool bold = false);

/// A heat-mapped 3×3 confusion matrix, rows gold and columns predicted (C, E, N, shown as
/// ⊥ / ⊨ / ⊭). Each cell shows its count and its share of the gold row; the shade is that share,
/// so a perfect classifier is a dark diagonal whatever the class sizes.
std::string confusion_svg(const Metrics& metrics, const std::string& title);

/// Bars of F1 for ⊥, ⊨, ⊭ and macro-F1: ours (`system_name`) and, when `reference` is not null,
/// the paper's row beside each (labelled with `reference_name`). Every bar carries its value.
/// A non-empty `note` is one line under the chart (e.g. why the paper's row is absent); the
/// chart widens to fit it.
std::string f1_svg(const Metrics& metrics,
                   const std::string& system_name,
                   const PaperRow* reference,
                   const std::string& reference_name,
                   const std::string& title,
                   const std::string& note = "");

}  // namespace cohex::eval
