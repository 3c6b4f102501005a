// The figure's text (issue 23, item 3): whole step texts, wrapped; the header naming the model,
// the episode file and the index; the scene graph's legend; HTML that is well-formed XML
// after its doctype, with the table in its own scroll box.

#include "explain/render.h"

#include <gtest/gtest.h>

#include "explain/test_episode.h"
#include "tests/xml_check.h"

namespace cohex::explain {
namespace {

ExplanationResult unexplained(const Episode& ep) {
  ExplanationResult r;
  r.failure_step = ep.failure_step;
  r.base_text = ep.explanation;
  r.reason = "no classifier was asked";
  return r;
}

TEST(RenderTest, LongStepTextsAreWrappedWhole) {
  Episode ep = testdata::sample_episode();
  ep.plan[4].text = "put the knife on the third countertop next to the sliced loaf of bread";
  std::string svg = explanation_svg(ep, unexplained(ep));
  EXPECT_EQ(svg.find("…"), std::string::npos);
  // Every word of the step is drawn, on more than one line of the timeline.
  EXPECT_NE(svg.find(">put the knife on the third countertop"), std::string::npos) << svg;
  EXPECT_NE(svg.find("loaf of bread</text>"), std::string::npos);
  EXPECT_EQ(svg.find(ep.plan[4].text + "</text>"), std::string::npos);  // not on one line
  std::string html = explanation_html(ep, unexplained(ep));
  EXPECT_NE(html.find(">" + ep.plan[4].text + "</span>"), std::string::npos);
}

TEST(RenderTest, TheHeaderNamesModelEpisodeFileAndIndex) {
  Episode ep = testdata::sample_episode();
  const FigureInfo info{"models/coherence", "data/episodes.json", 7};
  for (const std::string& page :
       {explanation_svg(ep, unexplained(ep), info), explanation_html(ep, unexplained(ep), info)}) {
    EXPECT_NE(page.find("model models/coherence · episode file data/episodes.json · index 7"),
              std::string::npos);
  }
  // Without the information the header says nothing false.
  EXPECT_EQ(explanation_html(ep, unexplained(ep)).find("index "), std::string::npos);
}

TEST(RenderTest, LegendAndWellFormedPages) {
  Episode ep = testdata::sample_episode();
  std::string svg = explanation_svg(ep, unexplained(ep));
  std::string html = explanation_html(ep, unexplained(ep));
  for (const std::string& page : {svg, html}) {
    EXPECT_NE(page.find("argument of the action"), std::string::npos);
    EXPECT_NE(page.find("rests on / inside"), std::string::npos);
    EXPECT_NE(page.find("stroke-dasharray"), std::string::npos);  // the legend's dashed edge
  }
  std::string root;
  EXPECT_EQ(testing::xml_well_formedness_error(svg, &root), "");
  EXPECT_EQ(root, "svg");
  ASSERT_EQ(html.rfind("<!DOCTYPE html>\n", 0), 0u);
  EXPECT_EQ(testing::xml_well_formedness_error(html.substr(16), &root), "");
  EXPECT_EQ(root, "html");
  EXPECT_NE(html.find("<div class=\"scroll\">\n<table>"), std::string::npos);
  // The pot is "empty" of liquid: said so.
  EXPECT_NE(svg.find(">no liquid<"), std::string::npos);
  EXPECT_EQ(svg.find(">empty<"), std::string::npos);
}

}  // namespace
}  // namespace cohex::explain
