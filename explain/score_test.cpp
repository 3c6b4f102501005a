// Scoring explain's final answers against the ground truth, on hand-built results whose
// judgement is known: one of each kind, a critical error and a false replacement among them.

#include "explain/score.h"

#include <gtest/gtest.h>

#include "core/error.h"
#include "explain/test_episode.h"

namespace cohex::explain {
namespace {

Episode with_truth(Coherence text, const std::string& family, const std::string& variant) {
  Episode ep = testdata::sample_episode();
  ExpectedVerdicts truth;
  truth.text = text;
  truth.template_text = Coherence::kE;
  ep.expected = truth;
  ep.failure_type = family;
  ep.variant = variant;
  return ep;
}

ExplanationResult ending(Outcome outcome, bool coherent) {
  ExplanationResult r;
  Refined f;
  f.outcome = outcome;
  f.coherent = coherent;
  r.refined = f;
  return r;
}

TEST(ExplainScore, CountsCriticalErrorsFalseReplacementsAndRightAnswers) {
  const std::vector<Episode> episodes = {
      with_truth(Coherence::kC, "dropped", "c"),        // accepted as given: critical error
      with_truth(Coherence::kC, "dropped", "c"),        // accepted after search: critical error
      with_truth(Coherence::kC, "blocking", "c"),       // replaced by the template: right
      with_truth(Coherence::kE, "blocking", "e"),       // kept: right
      with_truth(Coherence::kE, "action-failed", "e"),  // replaced: false replacement
      with_truth(Coherence::kN, "action-failed", "c"),  // fallback: neither
      testdata::sample_episode(),                       // no ground truth
  };
  const std::vector<ExplanationResult> results = {
      ending(Outcome::kAsGiven, true),    ending(Outcome::kAfterSearch, true),
      ending(Outcome::kByTemplate, true), ending(Outcome::kAsGiven, true),
      ending(Outcome::kByTemplate, true), ending(Outcome::kFallback, false),
      ending(Outcome::kAsGiven, true)};
  std::vector<const ExplanationResult*> ptrs;
  for (const auto& r : results) ptrs.push_back(&r);
  const ExplainScore s = score_explanations(episodes, ptrs);
  EXPECT_EQ(s.episodes, 7);
  EXPECT_EQ(s.without_truth, 1);
  EXPECT_EQ(s.total.episodes, 6);
  EXPECT_EQ(s.total.text_unsupported, 4);
  EXPECT_EQ(s.total.text_supported, 2);
  EXPECT_EQ(s.total.critical_errors, 2);
  EXPECT_EQ(s.total.false_replacements, 1);
  EXPECT_EQ(s.total.presented_coherent, 3);  // the template for a ⊥ text, a kept ⊨ text, and
                                             // the template that replaced a ⊨ text
  EXPECT_DOUBLE_EQ(s.total.critical_pct(), 50.0);
  EXPECT_DOUBLE_EQ(s.total.false_replacement_pct(), 50.0);
  EXPECT_DOUBLE_EQ(s.total.presented_coherent_pct(), 50.0);
  EXPECT_EQ(s.families.at("dropped").critical_errors, 2);
  EXPECT_EQ(s.families.at("blocking").critical_errors, 0);
  EXPECT_EQ(s.families.at("action-failed").false_replacements, 1);
  EXPECT_EQ(s.variants.at("c").episodes, 4);
  EXPECT_EQ(s.task_types.at("boil water").episodes, 6);
  const EpisodeScore one = score_episode(episodes[0], results[0]);
  EXPECT_TRUE(one.critical_error);
  EXPECT_TRUE(one.presented_text);
  EXPECT_FALSE(score_episode(episodes[6], results[6]).scored);

  const OrderedJson j = score_json(s);
  EXPECT_EQ(j["total"]["critical_errors"], 2);
  EXPECT_EQ(j["families"]["dropped"]["critical_errors"], 2);
  const std::string text = format_score(s);
  EXPECT_NE(text.find("1 of 7 episodes carry no ground truth"), std::string::npos) << text;
  EXPECT_NE(text.find("critical errors 2 of 4"), std::string::npos) << text;
  EXPECT_NE(score_html(s).find("false replacement"), std::string::npos);
}

TEST(ExplainScore, WithoutGroundTruthItSaysSo) {
  const std::vector<Episode> episodes = {testdata::sample_episode()};
  const ExplanationResult r = ending(Outcome::kAsGiven, true);
  const ExplainScore s = score_explanations(episodes, {&r});
  EXPECT_EQ(s.total.episodes, 0);
  EXPECT_NE(format_score(s).find("no episode carries ground truth"), std::string::npos);
  EXPECT_FALSE(score_json(s).contains("total"));
}

TEST(ExplainScore, GroundTruthIsReadFromTheEpisode) {
  Json doc = testdata::episode();
  doc["expected"] = {{"text", "C"}, {"plan", "N"}, {"scene", "C"}, {"template", "E"}};
  const Episode ep = parse_episode(doc, "t.json: episode 0");
  ASSERT_TRUE(ep.expected.has_value());
  EXPECT_EQ(ep.expected->text, Coherence::kC);
  EXPECT_EQ(ep.expected->scene, Coherence::kC);
  // Episodes written before "expected": the generator's labels beside the triplet.
  Json old = testdata::episode();
  old["label"] = "E";
  old["L_plan_exp"] = "N";
  old["L_obs_exp"] = "E";
  EXPECT_EQ(parse_episode(old, "t.json: episode 0").expected->plan, Coherence::kN);
  EXPECT_FALSE(testdata::sample_episode().expected.has_value());
  doc["expected"]["text"] = "yes";
  try {
    parse_episode(doc, "t.json: episode 0");
    FAIL() << "a bad label must be refused";
  } catch (const UserError& e) {
    EXPECT_NE(std::string(e.what()).find("t.json: episode 0: expected: field \"text\""),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace cohex::explain
