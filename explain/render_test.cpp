// The figure's text: whole step texts, wrapped; the header naming the model,
// the episode file and the index; the scene graph's legend; HTML that is well-formed XML
// after its doctype, with the table in its own scroll box.

#include "explain/render.h"

#include <gtest/gtest.h>

#include "explain/run_explain.h"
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
  const FigureInfo info{"models/coherence", "data/episodes.json", 7, ""};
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

// The paragraph of `page` that starts with `start`, up to the next "</p>".
std::string paragraph(const std::string& page, const std::string& start) {
  size_t at = page.find(start);
  if (at == std::string::npos) return "";
  return page.substr(at, page.find("</p>", at) - at);
}

// A model that leans ⊨ by a margin of 0.024 on every pair (the one-epoch model's 0.325 / 0.350
// / 0.326): below the default margin of 0.1, so no verdict of its is certain. The pages say so
// with the margin and the threshold, never "supported", and say what became of the text; the
// summary explains its "E?"; the plan rows carry the step numbers the text uses.
TEST(TrustAtTheSeams, ExplainShowsUncertainVerdictsAsUncertain) {
  const Episode ep = testdata::sample_episode();
  testdata::ConstantClassifier weak({0.325, 0.350, 0.326});
  const ExplanationResult r = explain_episode(ep, weak);
  ASSERT_FALSE(r.base_certain);
  ASSERT_TRUE(r.refined);
  ASSERT_FALSE(r.refined->coherent);
  const std::string html = explanation_html(ep, r);
  const std::string svg = explanation_svg(ep, r);
  const std::string given = paragraph(html, "<p><b>Given</b>");
  EXPECT_NE(given.find("uncertain (margin 0.02 &lt; 0.1), leaning ⊨ at the failure step 4"),
            std::string::npos)
      << given;
  EXPECT_NE(given.find("replaced by the template"), std::string::npos) << given;
  EXPECT_NE(svg.find("uncertain (margin 0.02 &lt; 0.1), leaning ⊨ at the failure step 4"),
            std::string::npos);
  for (const std::string& page : {html, svg}) {
    EXPECT_EQ(page.find("supported"), std::string::npos) << page;
  }
  // The fallback's verdict is stated as uncertain too, and the table marks its labels.
  EXPECT_NE(html.find("the classifier says uncertain (margin 0.02 &lt; 0.1), leaning ⊨"),
            std::string::npos);
  EXPECT_NE(html.find("<td>⊨?</td>"), std::string::npos);
  EXPECT_NE(html.find("? after a label: uncertain, the margin between its top two probabilities "
                      "was below 0.1"),
            std::string::npos);
  // The same classifier trusted (a margin of 0): a certain ⊨, said as supported and kept.
  RefineOptions trusting;
  trusting.min_margin = 0;
  const ExplanationResult kept = explain_episode(ep, weak, trusting);
  EXPECT_NE(paragraph(explanation_html(ep, kept), "<p><b>Given</b>")
                .find("⊨ supported at the failure step 4; kept as given"),
            std::string::npos);
  // Plan rows are numbered as the text counts steps: "failure step 4" is row 4.
  for (int k = 0; k < static_cast<int>(ep.plan.size()); ++k) {
    const bool in_plan = k <= r.failure_step;  // the plan shown ends at the failure
    EXPECT_NE(html.find(std::string("<span class=\"k") + (in_plan ? "" : " out") + "\">" +
                        std::to_string(k) + "</span>"),
              std::string::npos)
        << k;
    const std::string colour = in_plan ? "#212121" : "#9e9e9e";
    EXPECT_NE(svg.find("text-anchor=\"end\" font-weight=\"bold\" fill=\"" + colour + "\">" +
                       std::to_string(k) + "</text>"),
              std::string::npos)
        << k;
  }
  EXPECT_NE(html.find("<li class=\"failure\"><span class=\"k\">4</span>"), std::string::npos);
  // The summary of --all explains its "E?".
  ExplainOptions options;
  options.episode = "episodes.json";
  OrderedJson summary;
  summary["episodes"] = 1;
  summary["coherent"] = 0;
  for (const char* k : {"as_given", "after_search", "by_template", "uncertain", "fallback"}) {
    summary["outcomes"][k] = std::string(k) == "uncertain" ? 1 : 0;
  }
  summary["rows"] = OrderedJson::array({{{"index", 0},
                                         {"folder", "episode-0"},
                                         {"task", ep.task},
                                         {"family", "blocking_e"},
                                         {"base", "E?"},
                                         {"outcome", "uncertain"},
                                         {"how", "template fallback"},
                                         {"step", 4}}});
  const std::string page = summary_html(options, summary);
  EXPECT_NE(page.find("<td>E?</td>"), std::string::npos);
  EXPECT_NE(page.find("E? = entailed but uncertain: the margin between the top two probabilities "
                      "was below 0.1"),
            std::string::npos)
      << page;
}

}  // namespace
}  // namespace cohex::explain
