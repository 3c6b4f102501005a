// `cohex eval --rules-first`: the rule checker's label replaces the model's on the pairs it
// reads, free text keeps the model's, and predictions.jsonl records which decided.

#include <gtest/gtest.h>

#include "core/error.h"
#include "eval/predictions_file.h"
#include "eval/run_eval.h"

namespace cohex::eval {
namespace {

std::vector<PairRecord> two_pairs() {
  const std::string plan =
      "To make coffee, robot has this plan - move to coffee machine, turn on coffee machine, put "
      "mug in coffee machine.";
  return {
      // The authors' wrong_order template: the rule checker reads it (E).
      {"makeCoffee-x-autogen_wrong_order_e", "make coffee", "plan", plan,
       "Wrong plan - put mug in coffee machine after turn on coffee machine", "E"},
      // RoboFail-style free text: no template, so the model's label stays.
      {"makeCoffee-1_gt_step_9_gt_exp", "make coffee", "plan", plan,
       "The robot seems to have been confused by the shiny surface of the machine.", "N"},
  };
}

TEST(RulesFirst, TheRuleLabelReplacesTheModelsWhereTheTextIsRead) {
  const std::vector<PairRecord> data = two_pairs();
  std::vector<PredictionRow> rows(2);
  rows[0].label = Coherence::kC;  // the model is wrong on the template pair
  rows[0].probs = std::array<double, kNumCoherence>{0.5, 0.3, 0.2};
  rows[1].label = Coherence::kC;

  const RulesFirstCounts counts = apply_rules_first(data, &rows);
  EXPECT_EQ(counts.read, 1);
  EXPECT_EQ(counts.changed, 1);
  EXPECT_EQ(rows[0].label, Coherence::kE);
  ASSERT_TRUE(rows[0].rule);
  EXPECT_TRUE(rows[0].rule->read);
  EXPECT_EQ(rows[0].rule->fallback, Coherence::kC);
  EXPECT_FALSE(rows[0].rule->reason.empty());
  EXPECT_EQ(rows[1].label, Coherence::kC);
  ASSERT_TRUE(rows[1].rule);
  EXPECT_FALSE(rows[1].rule->read);
  EXPECT_EQ(rows[1].rule->fallback, Coherence::kC);
}

TEST(RulesFirst, AnAgreeingModelCountsAsReadButNotChanged) {
  const std::vector<PairRecord> data = two_pairs();
  std::vector<PredictionRow> rows(2);
  rows[0].label = Coherence::kE;
  const RulesFirstCounts counts = apply_rules_first(data, &rows);
  EXPECT_EQ(counts.read, 1);
  EXPECT_EQ(counts.changed, 0);
}

TEST(RulesFirst, ThePredictionsFileRecordsTheOverrideAndReadsBack) {
  const std::vector<PairRecord> data = two_pairs();
  std::vector<PredictionRow> rows(2);
  rows[0].label = Coherence::kN;
  rows[0].probs = std::array<double, kNumCoherence>{0.1, 0.2, 0.7};
  apply_rules_first(data, &rows);
  const std::string text = format_predictions_jsonl(data, rows);
  EXPECT_NE(text.find("\"label\":\"E\""), std::string::npos) << text;
  EXPECT_NE(text.find("\"rule_read\":true"), std::string::npos) << text;
  EXPECT_NE(text.find("\"fallback_label\":\"N\""), std::string::npos) << text;
  EXPECT_NE(text.find("\"rule_read\":false"), std::string::npos) << text;
  const std::vector<Coherence> back = parse_predictions_jsonl(text, "hybrid.jsonl", data);
  ASSERT_EQ(back.size(), 2u);
  EXPECT_EQ(back[0], Coherence::kE);
  EXPECT_EQ(back[1], Coherence::kN);
}

TEST(RulesFirst, FreeTextIsReadOnlyWhenAsked) {
  const std::vector<PairRecord> data = {
      {"warmWater-2_gt_step_9_gt_exp", "warm water", "observation",
       "Robot attempts to pick up cup. Robot sees bowl is inside robot gripper.",
       "The robot failed to pick up the cup and instead picked up a bowl.", "E"}};
  std::vector<PredictionRow> rows(1);
  rows[0].label = Coherence::kN;
  EXPECT_EQ(apply_rules_first(data, &rows).read, 0);
  EXPECT_EQ(rows[0].label, Coherence::kN);
  const RulesFirstCounts counts = apply_rules_first(data, &rows, /*free_text=*/true);
  EXPECT_EQ(counts.read, 1);
  EXPECT_EQ(counts.changed, 1);
  EXPECT_EQ(rows[0].label, Coherence::kE);
  ASSERT_TRUE(rows[0].rule);
  EXPECT_NE(rows[0].rule->reason.find("holding(Bowl)"), std::string::npos) << rows[0].rule->reason;
}

TEST(RulesFirst, FreeTextNeedsRulesFirst) {
  EvalCommandOptions o;
  o.data_path = "pairs.tsv";
  o.predictions_path = "p.jsonl";
  o.out_dir = "out";
  o.rules_free_text = true;
  try {
    run_eval(o, "cohex eval");
    FAIL() << "--rules-free-text without --rules-first was accepted";
  } catch (const UserError& e) {
    EXPECT_NE(std::string(e.what()).find("--rules-free-text"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace cohex::eval
