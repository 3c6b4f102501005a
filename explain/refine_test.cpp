// The refinement strategies of the paper (Sec. III-C) with a scripted classifier on the
// hand-built episode (test_episode.h): key frames 1, 3 and the failure step 4.

#include "explain/refine.h"

#include <gtest/gtest.h>

#include <functional>

#include "explain/graphic.h"
#include "explain/render.h"
#include "explain/test_episode.h"

namespace cohex::explain {
namespace {

class RuleClassifier : public PairClassifier {
 public:
  explicit RuleClassifier(std::function<Coherence(const std::string&, const std::string&)> rule)
      : rule_(std::move(rule)) {}
  PairLabel classify(const std::string& premise, const std::string& hypothesis) override {
    ++calls;
    PairLabel out;
    out.label = rule_(premise, hypothesis);
    out.probs = {0.1, 0.1, 0.1};
    out.probs[static_cast<size_t>(out.label)] = 0.8;
    return out;
  }
  int calls = 0;

 private:
  std::function<Coherence(const std::string&, const std::string&)> rule_;
};

TEST(SearchOrderTest, NearestToTheFailureFirst) {
  EXPECT_EQ(search_order({1, 3, 4}, 4), (std::vector<int>{3, 1}));
  EXPECT_EQ(search_order({0, 1, 2, 3, 5}, 2), (std::vector<int>{1, 3, 0, 5}));
  EXPECT_TRUE(search_order({4}, 4).empty());
}

TEST(RefineTest, SupportedExplanationIsKept) {
  Episode ep = testdata::sample_episode();
  RuleClassifier cls([](auto&, auto&) { return Coherence::kE; });
  ExplanationResult r = explain_episode(ep, cls);
  ASSERT_TRUE(r.refined);
  EXPECT_EQ(r.refined->step, 4);
  EXPECT_EQ(r.refined->how, "kept");
  EXPECT_EQ(r.refined->text, ep.explanation);
  EXPECT_EQ(r.classifications, 2);
  EXPECT_TRUE(r.searched.empty());
}

TEST(RefineTest, UnsupportedTextSearchesOnlyKeyFramesNearestFirst) {
  Episode ep = testdata::sample_episode();
  const std::string obs1 = observation_premise(ep, 1);
  RuleClassifier cls(
      [&](const std::string& p, auto&) { return p == obs1 ? Coherence::kE : Coherence::kN; });
  ExplanationResult r = explain_episode(ep, cls);
  EXPECT_EQ(r.base_verdict, Coherence::kN);
  EXPECT_EQ(r.key_frames, (std::vector<int>{1, 3, 4}));
  EXPECT_EQ(r.searched, (std::vector<int>{3, 1}));
  EXPECT_EQ(r.skipped, (std::vector<int>{0, 2}));  // navigation: no scene change
  ASSERT_TRUE(r.refined);
  EXPECT_EQ(r.refined->step, 1);
  EXPECT_EQ(r.refined->graphic, "plan+observation");
  EXPECT_EQ(r.refined->how, "key-frame search");
  EXPECT_EQ(r.refined->text, ep.explanation);
  EXPECT_EQ(r.classifications, 6);
  EXPECT_EQ(cls.calls, 6);
  ASSERT_EQ(r.refined->support.size(), 1u);
  EXPECT_EQ(r.refined->support[0].premise, obs1);
}

TEST(RefineTest, SearchingEveryStepWhenAsked) {
  Episode ep = testdata::sample_episode();
  RuleClassifier cls([](auto&, auto&) { return Coherence::kN; });
  RefineOptions opt;
  opt.key_frames_only = false;
  ExplanationResult r = explain_episode(ep, cls, opt);
  EXPECT_EQ(r.searched, (std::vector<int>{3, 2, 1, 0}));
  EXPECT_TRUE(r.skipped.empty());
}

TEST(RefineTest, FallsBackToOneGraphicPartAlone) {
  Episode ep = testdata::sample_episode();
  const std::string plan3 = plan_premise(ep, 3), obs3 = observation_premise(ep, 3);
  RuleClassifier cls([&](const std::string& p, auto&) {
    return p == plan3 ? Coherence::kC : p == obs3 ? Coherence::kE : Coherence::kN;
  });
  ExplanationResult r = explain_episode(ep, cls);
  ASSERT_TRUE(r.refined);
  EXPECT_EQ(r.refined->step, 3);
  EXPECT_EQ(r.refined->graphic, "observation");
  EXPECT_EQ(r.refined->how, "fallback");
  // base (2) + step 3 stopped at the plan's ⊥ (1) + step 1 (2) + the fallback's E^O_3 (1).
  EXPECT_EQ(r.classifications, 6);
  EXPECT_EQ(r.checks.back().phase, "fallback");
  EXPECT_TRUE(r.checks[1].composition.stopped_early);
}

TEST(RefineTest, NothingSupportsTheTextSaysWhy) {
  Episode ep = testdata::sample_episode();
  RuleClassifier cls([](auto&, auto&) { return Coherence::kN; });
  ExplanationResult r = explain_episode(ep, cls);
  EXPECT_FALSE(r.refined);
  EXPECT_NE(r.reason.find("none of the 2 key frames searched (steps 3, 1)"), std::string::npos)
      << r.reason;
  OrderedJson j = result_json(ep, r);
  EXPECT_FALSE(j["final"]["found"].get<bool>());
  EXPECT_EQ(j["final"]["reason"], r.reason);
  EXPECT_EQ(j["searched"], OrderedJson({3, 1}));
}

TEST(RefineTest, ContradictedTextIsReplacedByTheTemplateAndRechecked) {
  Episode ep = testdata::sample_episode();
  const std::string tmpl = template_text(ep, 4);
  RuleClassifier cls(
      [&](auto&, const std::string& h) { return h == tmpl ? Coherence::kE : Coherence::kC; });
  ExplanationResult r = explain_episode(ep, cls);
  EXPECT_EQ(r.base_verdict, Coherence::kC);
  ASSERT_TRUE(r.template_text);
  EXPECT_EQ(*r.template_text, tmpl);
  ASSERT_TRUE(r.refined);
  EXPECT_EQ(r.refined->text, tmpl);
  EXPECT_EQ(r.refined->step, 4);
  EXPECT_EQ(r.refined->how, "template");
  EXPECT_EQ(r.classifications, 1 + 2);  // base stopped at the first ⊥, then the re-check
  OrderedJson j = result_json(ep, r);
  EXPECT_EQ(j["refined"]["text"], tmpl);
  EXPECT_EQ(j["checks"][1]["phase"], "template");
  EXPECT_EQ(j["checks"][1]["classifications"][0]["probs"]["E"], 0.8);
}

TEST(RefineTest, ContradictedTemplateEndsWithAReason) {
  Episode ep = testdata::sample_episode();
  RuleClassifier cls([](auto&, auto&) { return Coherence::kC; });
  ExplanationResult r = explain_episode(ep, cls);
  EXPECT_FALSE(r.refined);
  EXPECT_NE(r.reason.find("so is the template"), std::string::npos) << r.reason;
}

TEST(RefineTest, UnsupportedTemplateGoesThroughTheKeyFrameSearch) {
  Episode ep = testdata::sample_episode();
  const std::string tmpl = template_text(ep, 4), plan3 = plan_premise(ep, 3);
  RuleClassifier cls([&](const std::string& p, const std::string& h) {
    if (h != tmpl) return Coherence::kC;
    return p == plan3 ? Coherence::kE : Coherence::kN;
  });
  ExplanationResult r = explain_episode(ep, cls);
  ASSERT_TRUE(r.refined);
  EXPECT_EQ(r.refined->step, 3);
  EXPECT_EQ(r.refined->text, tmpl);
  EXPECT_EQ(r.refined->how, "template + key-frame search");
}

TEST(RenderTest, SubGraphBoxesDoNotOverlapAndTextWraps) {
  Episode ep = testdata::sample_episode();
  for (int step = 0; step <= 4; ++step) {
    SubGraph sg = observation_subgraph(ep, step);
    auto boxes = layout_subgraph(ep.after[static_cast<size_t>(step)], sg);
    ASSERT_EQ(boxes.size(), sg.nodes.size());
    for (size_t a = 0; a < boxes.size(); ++a) {
      for (size_t b = a + 1; b < boxes.size(); ++b) {
        EXPECT_FALSE(boxes_overlap(boxes[a], boxes[b])) << boxes[a].id << " / " << boxes[b].id;
      }
    }
  }
  // The egg rests on the pot, which rests on the burner: three layers, top down.
  SubGraph sg = observation_subgraph(ep, 4);
  auto boxes = layout_subgraph(ep.after[4], sg);
  auto y_of = [&](const std::string& id) {
    for (const auto& b : boxes) {
      if (b.id == id) return b.y;
    }
    return -1.0;
  };
  EXPECT_LT(y_of("Egg"), y_of("Pot"));
  EXPECT_LT(y_of("Pot"), y_of("StoveBurner-1"));
  auto lines = wrap_text("one two three four five six", 9);
  EXPECT_EQ(lines, (std::vector<std::string>{"one two", "three", "four five", "six"}));
}

}  // namespace
}  // namespace cohex::explain
