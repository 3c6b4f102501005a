#pragma once
// The explanation as a figure: the plan as a timeline with
// the failure step (and the step whose graphic is shown) marked and every step's text in full,
// wrapped; the scene sub-graph E^{O_j} of that step (explain/layout.h: boxes in support layers,
// edges routed around boxes, labels on their edges) with a legend; and the final text.
// explanation.svg is one fixed-width picture; explanation.html lays the same parts out as
// panels that wrap at any width from 800 px instead of shrinking, with the table of
// classifications in a box of its own that scrolls, self-contained (inline SVG and CSS).
// Both state a verdict no more firmly than explanation.json holds it: one below the margin is
// "uncertain (margin m < T), leaning ⊨", never "supported", together with what became of the
// text (kept as given, replaced by the template); plan rows are numbered as the text counts
// steps ("failure step N" is row N).

#include <string>

#include "explain/episode.h"
#include "explain/layout.h"
#include "explain/refine.h"

namespace cohex::explain {

/// What the figure's header names besides the episode itself (empty fields are left out).
struct FigureInfo {
  std::string model;         // the classifier's model folder
  std::string episode_file;  // the episode JSON file
  int index = -1;            // the episode's index in that file (-1: not named)
  std::string warning;       // shown under the header, e.g. a degenerate model ("" for none)
};

/// The standalone SVG figure of a result.
std::string explanation_svg(const Episode& episode,
                            const ExplanationResult& result,
                            const FigureInfo& info = {});

/// The self-contained HTML page: the header, the plan, the scene sub-graph, the textual
/// explanation and the table of classifications.
std::string explanation_html(const Episode& episode,
                             const ExplanationResult& result,
                             const FigureInfo& info = {});

}  // namespace cohex::explain
