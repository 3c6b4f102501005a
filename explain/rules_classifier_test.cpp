// explain --rules-first: the rule checker labels the (premise, text) pairs it reads, the model
// the rest; generated episodes' templates are all read, so a model that answers ⊨ to everything
// no longer presents a contradicted text as coherent.

#include "explain/rules_classifier.h"

#include <gtest/gtest.h>

#include "explain/graphic.h"
#include "explain/refine.h"
#include "explain/score.h"
#include "generator/generator.h"
#include "generator/task_library.h"
#include "tests/testing.h"

namespace cohex::explain {
namespace {

// Answers one label with a firm margin to every pair; counts the calls.
class ConstantClassifier : public PairClassifier {
 public:
  explicit ConstantClassifier(Coherence label) : label_(label) {}
  PairLabel classify(const std::string&, const std::string&) override {
    ++calls;
    PairLabel out;
    out.label = label_;
    out.probs[static_cast<size_t>(label_)] = 0.9;
    out.probs[(static_cast<size_t>(label_) + 1) % 3] = 0.1;
    out.model_label = to_string(label_);
    return out;
  }
  int calls = 0;

 private:
  Coherence label_;
};

// Generated episodes of the paper's configuration, with their ground truth.
std::vector<Episode> generated_episodes(int count, uint64_t seed) {
  const auto root = testing::source_dir();
  generator::GeneratorConfig config =
      generator::read_generator_config((root / "configs/datagen/paper-cf.json").string());
  config.seed = seed;
  config.count = count;
  generator::GenerationReport report;
  const auto library = generator::read_task_library((root / "configs/tasks").string());
  std::vector<Episode> out;
  for (const auto& r : generator::generate(config, library, nullptr, &report)) {
    out.push_back(parse_episode(generator::episode_json(r), "generated"));
  }
  return out;
}

TEST(RulesFirstClassifier, TheRuleCheckerLabelsWhatItReadsAndTheModelTheRest) {
  ConstantClassifier model(Coherence::kN);
  RulesFirstClassifier rules(model, {});
  const Episode ep = generated_episodes(1, 3).at(0);
  const PairLabel plan =
      rules.classify_premise(plan_premise(ep, ep.failure_step), ep.explanation, PremiseKind::kPlan);
  EXPECT_EQ(plan.source, LabelSource::kRules);
  EXPECT_FALSE(plan.rule_reason.empty());
  EXPECT_DOUBLE_EQ(label_margin(plan), 1.0) << "a rule label is certain";
  EXPECT_EQ(plan.label, ep.expected->plan) << ep.explanation;
  const PairLabel obs = rules.classify_premise(observation_premise(ep, ep.explained_step),
                                               ep.explanation, PremiseKind::kObservation);
  EXPECT_EQ(obs.source, LabelSource::kRules);
  EXPECT_EQ(obs.label, ep.expected->scene) << ep.explanation;
  EXPECT_EQ(model.calls, 0);
  // Text the rule checker cannot read, and a premise of no known kind, go to the model.
  const PairLabel unread = rules.classify_premise(plan_premise(ep, ep.failure_step),
                                                  "Something odd happened.", PremiseKind::kPlan);
  EXPECT_EQ(unread.source, LabelSource::kModel);
  EXPECT_EQ(unread.label, Coherence::kN);
  EXPECT_EQ(rules.classify("a", "b").source, LabelSource::kModel);
  EXPECT_EQ(model.calls, 2);
  EXPECT_EQ(rules.rule_labels(), 2);
  EXPECT_EQ(rules.model_labels(), 2);
}

// A model that calls everything supported accepts every contradicted text; with the rule
// checker first, none is accepted, and each classification says who made it.
TEST(RulesFirstClassifier, NoContradictedTextIsPresentedAsCoherent) {
  const std::vector<Episode> episodes = generated_episodes(40, 11);
  ConstantClassifier model(Coherence::kE);
  RulesFirstClassifier rules(model, {});
  std::vector<ExplanationResult> alone, first;
  for (const Episode& ep : episodes) {
    alone.push_back(explain_episode(ep, model));
    first.push_back(explain_episode(ep, rules));
  }
  std::vector<const ExplanationResult*> a, f;
  for (size_t k = 0; k < episodes.size(); ++k) {
    a.push_back(&alone[k]);
    f.push_back(&first[k]);
  }
  const ExplainScore without = score_explanations(episodes, a);
  const ExplainScore with = score_explanations(episodes, f);
  ASSERT_EQ(with.total.episodes, 40);
  ASSERT_GT(with.total.text_unsupported, 10);
  EXPECT_EQ(without.total.critical_errors, without.total.text_unsupported);
  EXPECT_EQ(with.total.critical_errors, 0);
  EXPECT_EQ(with.total.false_replacements, 0);
  int rule_labels = 0;
  for (const auto& r : first) {
    for (const auto& c : r.checks) {
      for (const auto& k : c.composition.classified)
        rule_labels += k.result.source == LabelSource::kRules;
    }
  }
  EXPECT_GT(rule_labels, 0);
  const OrderedJson doc = result_json(episodes[0], first[0]);
  const auto& cls = doc["checks"][0]["classifications"][0];
  EXPECT_EQ(cls["source"], "rules");
  EXPECT_TRUE(cls.contains("rule_reason"));
  EXPECT_FALSE(cls.contains("probs")) << "a rule label has no probabilities";
}

}  // namespace
}  // namespace cohex::explain
