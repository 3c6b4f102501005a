// The refinement strategies of the paper (Sec. III-C) with a scripted classifier on
// the hand-built episode (test_episode.h): key frames 1, 3 and the failure step 4 (and a later
// key frame 5 when the episode goes on).

#include "explain/refine.h"

#include <gtest/gtest.h>

#include <functional>

#include "core/error.h"
#include "explain/graphic.h"
#include "explain/render.h"
#include "explain/test_episode.h"

namespace cohex::explain {
namespace {

// What the scripted classifier says of a pair: a label and its probability (the other two
// share the rest), so that the margin can be made small.
struct Says {
  Says(Coherence l, double top = 0.8) : label(l), p(top) {}  // NOLINT: implicit on purpose
  Coherence label;
  double p;
};

class RuleClassifier : public PairClassifier {
 public:
  explicit RuleClassifier(std::function<Says(const std::string&, const std::string&)> rule)
      : rule_(std::move(rule)) {}
  PairLabel classify(const std::string& premise, const std::string& hypothesis) override {
    ++calls;
    Says s = rule_(premise, hypothesis);
    PairLabel out;
    out.label = s.label;
    out.probs = {(1 - s.p) / 2, (1 - s.p) / 2, (1 - s.p) / 2};
    out.probs[static_cast<size_t>(out.label)] = s.p;
    return out;
  }
  int calls = 0;

 private:
  std::function<Says(const std::string&, const std::string&)> rule_;
};

constexpr double kWeak = 0.38;  // margin 0.07, below the default 0.1

// The sample episode going on after the failure (as datagen's continue_after_failure writes
// it): step 5 picks up the egg, a key frame after the failure at step 4.
Episode continued_episode() {
  Json doc = testdata::episode();
  Json& step5 = doc["plan"][5];
  step5["action"] = "(pick_up, Egg)";
  step5["text"] = "pick up egg";
  step5["executed"] = true;
  step5["ok"] = true;
  Json edges = doc["observations"][4]["graph"]["edges"];
  Json kept = Json::array();
  for (const auto& e : edges) {
    if (e["source"] != "Egg") kept.push_back(e);
  }
  kept.push_back(testdata::edge("Egg", "inside", "RobotGripper"));
  doc["observations"].push_back({{"step", 5}, {"time", "00:30"}, {"graph", testdata::graph(kept)}});
  return parse_episode(doc, "test.json: episode 0");
}

TEST(SearchOrderTest, NearestToTheFailureFirst) {
  EXPECT_EQ(search_order({1, 3, 4}, 4), (std::vector<int>{3, 1}));
  EXPECT_EQ(search_order({0, 1, 2, 3, 5}, 2), (std::vector<int>{1, 3, 0, 5}));
  EXPECT_TRUE(search_order({4}, 4).empty());
}

TEST(RefineTest, LabelMarginIsTheGapBetweenTheTopTwo) {
  PairLabel l;
  l.probs = {0.488, 0.497, 0.015};
  EXPECT_NEAR(label_margin(l), 0.009, 1e-12);
  l.probs = {0.1, 0.1, 0.8};
  EXPECT_NEAR(label_margin(l), 0.7, 1e-12);
}

TEST(RefineTest, SupportedExplanationIsKept) {
  Episode ep = testdata::sample_episode();
  RuleClassifier cls([](auto&, auto&) { return Coherence::kE; });
  ExplanationResult r = explain_episode(ep, cls);
  ASSERT_TRUE(r.refined);
  EXPECT_EQ(r.refined->step, 4);
  EXPECT_EQ(r.refined->how, Resolution::kKept);
  EXPECT_EQ(r.refined->outcome, Outcome::kAsGiven);
  EXPECT_TRUE(r.refined->coherent);
  EXPECT_EQ(r.refined->text, ep.explanation);
  EXPECT_EQ(r.classifications, 2);
  EXPECT_TRUE(r.searched.empty());
  EXPECT_FALSE(r.template_text);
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
  EXPECT_EQ(r.refined->graphic, GraphicParts::kPlanAndObservation);
  EXPECT_EQ(r.refined->how, Resolution::kKeyFrameSearch);
  EXPECT_EQ(r.refined->outcome, Outcome::kAfterSearch);
  EXPECT_EQ(r.refined->text, ep.explanation);
  EXPECT_EQ(r.classifications, 6);
  // The plan premise E^π_4 is the same at every searched step: the model is asked once.
  EXPECT_EQ(r.model_calls, 4);
  EXPECT_EQ(cls.calls, 4);
  ASSERT_EQ(r.refined->support.size(), 1u);
  EXPECT_EQ(r.refined->support[0].premise, obs1);
}

// A claim about the failing step ("could not pick up the pot") is checked against the plan up
// to the failure at every searched step: a plan cut at step 3 would no longer hold the step it
// names, and the scripted classifier says ⊥ to such a plan.
TEST(RefineTest, PlanClaimsAreCheckedAgainstThePlanUpToTheFailure) {
  Episode ep = testdata::sample_episode();
  const std::string plan4 = plan_premise(ep, 4), obs3 = observation_premise(ep, 3);
  RuleClassifier cls([&](const std::string& p, auto&) -> Says {
    if (p.rfind("To boil water", 0) == 0 && p != plan4) return Coherence::kC;
    return p == obs3 ? Coherence::kE : Coherence::kN;
  });
  ExplanationResult r = explain_episode(ep, cls);
  ASSERT_TRUE(r.refined);
  EXPECT_TRUE(r.refined->coherent);
  EXPECT_EQ(r.refined->step, 3);
  EXPECT_EQ(r.refined->plan_step, 4);
  EXPECT_EQ(r.refined->graphic, GraphicParts::kPlanAndObservation);
  for (const auto& c : r.checks) {
    EXPECT_EQ(c.plan_step, 4);
    EXPECT_EQ(c.composition.classified.at(0).premise, plan4);
    EXPECT_EQ(c.composition.classified.at(0).premise_name, "E^pi_4");
  }
  OrderedJson j = result_json(ep, r);
  EXPECT_EQ(j["checks"][1]["plan_premise"], "E^pi_4");
  EXPECT_EQ(j["checks"][1]["observation_premise"], "E^O_3");
  EXPECT_EQ(j["refined"]["plan_step"], 4);
}

TEST(RefineTest, SearchingEveryStepWhenAsked) {
  Episode ep = testdata::sample_episode();
  RuleClassifier cls([](auto&, auto&) { return Coherence::kN; });
  RefineOptions opt;
  opt.key_frames_only = false;
  ExplanationResult r = explain_episode(ep, cls, opt);
  // The text's search, then the template's, over the same steps.
  EXPECT_EQ(r.searched, (std::vector<int>{3, 2, 1, 0}));
  EXPECT_TRUE(r.skipped.empty());
}

TEST(RefineTest, AttemptsLimitTheSearch) {
  Episode ep = testdata::sample_episode();
  const std::string obs1 = observation_premise(ep, 1);
  RuleClassifier cls(
      [&](const std::string& p, auto&) { return p == obs1 ? Coherence::kE : Coherence::kN; });
  RefineOptions opt;
  opt.max_attempts = 1;
  ExplanationResult r = explain_episode(ep, cls, opt);
  EXPECT_EQ(r.searched, (std::vector<int>{3}));  // step 1 would have supported it
  ASSERT_TRUE(r.refined);
  EXPECT_EQ(r.refined->how, Resolution::kTemplateFallback);
}

TEST(RefineTest, KeyFramesAfterTheFailureAreSearched) {
  Episode ep = continued_episode();
  ASSERT_EQ(ep.after.size(), 6u);
  const std::string obs5 = observation_premise(ep, 5);
  RuleClassifier cls(
      [&](const std::string& p, auto&) { return p == obs5 ? Coherence::kE : Coherence::kN; });
  ExplanationResult r = explain_episode(ep, cls);
  EXPECT_EQ(r.key_frames, (std::vector<int>{1, 3, 4, 5}));
  EXPECT_EQ(r.searched, (std::vector<int>{3, 5}));  // 3 and 5 are as near; the earlier first
  ASSERT_TRUE(r.refined);
  EXPECT_TRUE(r.refined->coherent);
  EXPECT_EQ(r.refined->step, 5);
  EXPECT_EQ(r.refined->plan_step, 4);  // the plan shown stops at the failure
  EXPECT_EQ(r.checks.back().composition.classified.at(0).premise, plan_premise(ep, 4));
  // Without the later steps the search does not find it.
  RefineOptions before;
  before.search_after_failure = false;
  ExplanationResult b = explain_episode(ep, cls, before);
  EXPECT_EQ(b.searched, (std::vector<int>{3, 1}));
  ASSERT_TRUE(b.refined);
  EXPECT_FALSE(b.refined->coherent);
  // The SVG draws the later step's sub-graph and the plan up to the failure.
  std::string svg = explanation_svg(ep, r);
  EXPECT_NE(svg.find("steps 0–4"), std::string::npos);
  EXPECT_NE(svg.find("pick up egg"), std::string::npos);
}

TEST(RefineTest, FallsBackToOneGraphicPartAlone) {
  Episode ep = testdata::sample_episode();
  const std::string plan4 = plan_premise(ep, 4), obs3 = observation_premise(ep, 3);
  // The plan contradicts the text, but weakly: the search runs, every composition stops at the
  // plan's ⊥, and the observation of step 3 alone supports the text.
  RuleClassifier cls([&](const std::string& p, auto&) -> Says {
    if (p == plan4) return {Coherence::kC, kWeak};
    return p == obs3 ? Coherence::kE : Coherence::kN;
  });
  ExplanationResult r = explain_episode(ep, cls);
  EXPECT_EQ(r.base_verdict, Coherence::kC);
  EXPECT_FALSE(r.base_certain);
  EXPECT_FALSE(r.template_text);  // an uncertain ⊥ searches before replacing the text
  ASSERT_TRUE(r.refined);
  EXPECT_EQ(r.refined->step, 3);
  EXPECT_EQ(r.refined->graphic, GraphicParts::kObservation);
  EXPECT_EQ(r.refined->how, Resolution::kSinglePart);
  EXPECT_EQ(r.refined->outcome, Outcome::kAfterSearch);
  EXPECT_EQ(r.checks.back().phase, CheckPhase::kSinglePart);
  EXPECT_TRUE(r.checks[1].composition.stopped_early);
  RefineOptions no_single;
  no_single.fallback_single = false;
  EXPECT_EQ(explain_episode(ep, cls, no_single).refined->how, Resolution::kTemplateFallback);
}

TEST(RefineTest, NothingSupportsTheTextThenTheTemplateIsTriedAndPresented) {
  Episode ep = testdata::sample_episode();
  RuleClassifier cls([](auto&, auto&) { return Coherence::kN; });
  ExplanationResult r = explain_episode(ep, cls);
  // After the failed ⊭ search, the template at the failure step and its own search.
  ASSERT_TRUE(r.template_text);
  std::vector<std::string> phases;
  for (const auto& c : r.checks) phases.push_back(to_string(c.phase));
  EXPECT_EQ(phases, (std::vector<std::string>{"base", "search", "search", "template",
                                              "template-search", "template-search"}));
  ASSERT_TRUE(r.refined);
  EXPECT_EQ(r.refined->text, *r.template_text);
  EXPECT_EQ(r.refined->step, 4);
  EXPECT_EQ(r.refined->how, Resolution::kTemplateFallback);
  EXPECT_EQ(r.refined->outcome, Outcome::kFallback);
  EXPECT_EQ(r.refined->verdict, Coherence::kN);
  EXPECT_FALSE(r.refined->coherent);
  EXPECT_NE(r.reason.find("none of the 2 key frames searched (steps 3, 1)"), std::string::npos)
      << r.reason;
  EXPECT_NE(r.reason.find("the template is not supported"), std::string::npos) << r.reason;
  OrderedJson j = result_json(ep, r);
  EXPECT_TRUE(j["final"]["presented"].get<bool>());
  EXPECT_FALSE(j["final"]["coherent"].get<bool>());
  EXPECT_EQ(j["final"]["outcome"], "fallback");
  EXPECT_EQ(j["final"]["reason"], r.reason);
  EXPECT_TRUE(j["refined"]["fallback"].get<bool>());
  EXPECT_EQ(j["searched"], OrderedJson({3, 1}));
}

TEST(RefineTest, UnsupportedTextThenASupportedTemplate) {
  Episode ep = testdata::sample_episode();
  const std::string tmpl = template_text(ep, 4);
  RuleClassifier cls(
      [&](auto&, const std::string& h) { return h == tmpl ? Coherence::kE : Coherence::kN; });
  ExplanationResult r = explain_episode(ep, cls);
  ASSERT_TRUE(r.refined);
  EXPECT_EQ(r.refined->how, Resolution::kTemplate);
  EXPECT_EQ(r.refined->outcome, Outcome::kByTemplate);
  EXPECT_TRUE(r.refined->coherent);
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
  EXPECT_EQ(r.refined->how, Resolution::kTemplate);
  EXPECT_TRUE(r.searched.empty());      // a firm ⊥ replaces the text at once
  EXPECT_EQ(r.classifications, 1 + 2);  // base stopped at the first ⊥, then the re-check
  OrderedJson j = result_json(ep, r);
  EXPECT_EQ(j["refined"]["text"], tmpl);
  EXPECT_EQ(j["checks"][1]["phase"], "template");
  EXPECT_EQ(j["checks"][1]["classifications"][0]["probs"]["E"], 0.8);
}

TEST(RefineTest, TemplateIsPresentedAfterAContradictedTemplateVerdict) {
  Episode ep = testdata::sample_episode();
  RuleClassifier cls([](auto&, auto&) { return Coherence::kC; });
  ExplanationResult r = explain_episode(ep, cls);
  ASSERT_TRUE(r.refined);
  EXPECT_EQ(r.refined->text, template_text(ep, 4));
  EXPECT_EQ(r.refined->how, Resolution::kTemplateFallback);
  EXPECT_EQ(r.refined->outcome, Outcome::kFallback);
  EXPECT_EQ(r.refined->verdict, Coherence::kC);
  EXPECT_FALSE(r.refined->coherent);
  EXPECT_TRUE(r.searched.empty());  // a firm ⊥ template is not searched
  EXPECT_NE(r.reason.find("the template is contradicted"), std::string::npos) << r.reason;
  OrderedJson j = result_json(ep, r);
  EXPECT_EQ(j["refined"]["verdict"], "C");
  EXPECT_EQ(j["final"]["verdict"], "C");
  std::string html = explanation_html(ep, r);
  EXPECT_NE(html.find("Presented as the fallback"), std::string::npos);
  EXPECT_NE(explanation_svg(ep, r).find("Fallback: the template"), std::string::npos);
}

TEST(RefineTest, UnsupportedTemplateGoesThroughTheKeyFrameSearch) {
  Episode ep = testdata::sample_episode();
  const std::string tmpl = template_text(ep, 4), obs3 = observation_premise(ep, 3);
  RuleClassifier cls([&](const std::string& p, const std::string& h) {
    if (h != tmpl) return Coherence::kC;
    return p == obs3 ? Coherence::kE : Coherence::kN;
  });
  ExplanationResult r = explain_episode(ep, cls);
  ASSERT_TRUE(r.refined);
  EXPECT_EQ(r.refined->step, 3);
  EXPECT_EQ(r.refined->text, tmpl);
  EXPECT_EQ(r.refined->how, Resolution::kTemplateSearch);
  EXPECT_EQ(r.refined->outcome, Outcome::kByTemplate);
}

// Weak calls are not presented as coherent (⊨ at P=0.497 against ⊥ at 0.488 is a coin toss,
// not a verdict).
TEST(RefineTest, AVerdictBelowTheMarginIsUncertain) {
  Episode ep = testdata::sample_episode();
  RuleClassifier cls([](auto&, auto&) -> Says { return {Coherence::kE, kWeak}; });
  ExplanationResult r = explain_episode(ep, cls);
  EXPECT_EQ(r.base_verdict, Coherence::kE);
  EXPECT_FALSE(r.base_certain);
  EXPECT_EQ(r.searched, (std::vector<int>{3, 1}));  // searched for a firmer one
  ASSERT_TRUE(r.refined);
  EXPECT_EQ(r.refined->how, Resolution::kTemplateFallback);
  EXPECT_EQ(r.refined->outcome, Outcome::kUncertain);
  EXPECT_EQ(r.refined->verdict, Coherence::kE);
  EXPECT_FALSE(r.refined->coherent);
  EXPECT_NEAR(r.refined->margin, kWeak - (1 - kWeak) / 2, 1e-12);
  EXPECT_NE(r.reason.find("too small a margin"), std::string::npos) << r.reason;
  OrderedJson j = result_json(ep, r);
  EXPECT_FALSE(j["base"]["certain"].get<bool>());
  EXPECT_EQ(j["final"]["outcome"], "uncertain");
  // A margin of 0.05 is enough when asked for.
  RefineOptions lenient;
  lenient.min_margin = 0.05;
  ExplanationResult k = explain_episode(ep, cls, lenient);
  EXPECT_EQ(k.refined->how, Resolution::kKept);
  EXPECT_TRUE(k.refined->coherent);
  // A firm ⊨ at a searched step wins over the weak one at the failure.
  const std::string obs1 = observation_premise(ep, 1);
  RuleClassifier firm_at_1([&](const std::string& p, auto&) -> Says {
    return p == obs1 ? Says(Coherence::kE) : Says(Coherence::kE, kWeak);
  });
  ExplanationResult f = explain_episode(ep, firm_at_1);
  EXPECT_EQ(f.refined->step, 1);
  EXPECT_EQ(f.refined->outcome, Outcome::kAfterSearch);
  lenient.min_margin = 2;
  EXPECT_THROW(explain_episode(ep, cls, lenient), UserError);
}

}  // namespace
}  // namespace cohex::explain
