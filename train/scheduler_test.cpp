// The training policy (validation points, best selection, stopping, state round trip), the
// epoch order and the label mapping.

#include "train/scheduler.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>

#include "tests/testing.h"
#include "train/data.h"

namespace cohex::train {
namespace {

TEST(EpochOrder, FileOrderWithoutShuffle) {
  auto order = epoch_order(5, /*shuffle=*/false, 7, 3);
  EXPECT_EQ(order, (std::vector<int64_t>{0, 1, 2, 3, 4}));
}

TEST(EpochOrder, SeededPermutationPerEpoch) {
  const int64_t n = 50;
  auto a = epoch_order(n, true, 0, 0);
  auto sorted = a;
  std::sort(sorted.begin(), sorted.end());
  std::vector<int64_t> identity(n);
  std::iota(identity.begin(), identity.end(), 0);
  EXPECT_EQ(sorted, identity);               // a permutation
  EXPECT_NE(a, identity);                    // actually shuffled
  EXPECT_EQ(a, epoch_order(n, true, 0, 0));  // deterministic
  EXPECT_NE(a, epoch_order(n, true, 0, 1));  // another epoch, another order
  EXPECT_NE(a, epoch_order(n, true, 1, 0));  // another seed, another order
  EXPECT_NE(epoch_order(n, true, 1, 0), epoch_order(n, true, 0, 1));
}

TEST(EpochOrder, RoughlyUniform) {
  // Every row lands in position 0 about equally often over many epochs (Fisher–Yates with
  // unbiased draws): 3000 epochs × 1/6 = 500 each; allow ±20%.
  std::vector<int> first(6, 0);
  for (int e = 0; e < 3000; ++e) ++first[static_cast<size_t>(epoch_order(6, true, 42, e)[0])];
  for (int count : first) {
    EXPECT_GT(count, 400);
    EXPECT_LT(count, 600);
  }
}

TEST(Batches, LastBatchMayBeShort) {
  EXPECT_EQ(batches_per_epoch(24, 4), 6);
  EXPECT_EQ(batches_per_epoch(25, 4), 7);
  EXPECT_EQ(batches_per_epoch(3, 8), 1);
}

TEST(LabelMapping, ByNameWhateverTheOrder) {
  model::ClassifierConfig c;
  c.id2label = {"CONTRADICTION", "NEUTRAL", "ENTAILMENT"};
  auto idx = output_index_by_coherence(c, "m");
  EXPECT_EQ(idx[static_cast<int>(Coherence::kC)], 0);
  EXPECT_EQ(idx[static_cast<int>(Coherence::kN)], 1);
  EXPECT_EQ(idx[static_cast<int>(Coherence::kE)], 2);
  c.id2label = {"LABEL_0", "LABEL_1", "LABEL_2"};
  EXPECT_THROW(output_index_by_coherence(c, "m"), UserError);
  c.id2label = {"entailment", "entailment", "neutral"};
  EXPECT_THROW(output_index_by_coherence(c, "m"), UserError);
}

TrainOptions options_with(int epochs, int batch) {
  TrainOptions t;
  t.epochs = epochs;
  t.batch_size = batch;
  return t;
}

TEST(TrainingScheduler, EpochPositionsAndValidationAtEpochEnds) {
  TrainingScheduler s(options_with(2, 4), /*examples=*/10);  // 3 batches per epoch
  EXPECT_EQ(s.total_steps(), 6);
  std::vector<int64_t> due;
  while (s.keep_going()) {
    s.advance();
    if (s.validation_due()) due.push_back(s.step());
  }
  EXPECT_EQ(due, (std::vector<int64_t>{3, 6}));
}

TEST(TrainingScheduler, ValidationEveryNStepsAndAtTheEnd) {
  TrainOptions t = options_with(1, 1);
  t.eval_every.epoch = false;
  t.eval_every.steps = 4;
  TrainingScheduler s(t, 10);
  std::vector<int64_t> due;
  while (s.keep_going()) {
    s.advance();
    if (s.validation_due()) due.push_back(s.step());
  }
  EXPECT_EQ(due, (std::vector<int64_t>{4, 8, 10}));
}

TEST(TrainingScheduler, BestByMacroF1KeepsTheEarlierOnTies) {
  TrainingScheduler s(options_with(3, 1), 2);
  s.advance();
  EXPECT_TRUE(s.record_validation(0.5, 1.0, Json{{"macro_f1", 0.5}}));
  s.advance();
  EXPECT_FALSE(s.record_validation(0.5, 0.1, Json{{"macro_f1", 0.5}}));
  s.advance();
  EXPECT_TRUE(s.record_validation(0.7, 2.0, Json{{"macro_f1", 0.7}}));
  s.advance();
  EXPECT_FALSE(s.record_validation(0.6, 0.0, Json{{"macro_f1", 0.6}}));
  EXPECT_EQ(s.best_step(), 3);
  EXPECT_DOUBLE_EQ(s.best_metrics().at("macro_f1").get<double>(), 0.7);
  EXPECT_DOUBLE_EQ(s.last_metrics().at("macro_f1").get<double>(), 0.6);
}

TEST(TrainingScheduler, BestByLossOrLast) {
  TrainOptions t = options_with(3, 1);
  t.select_best = SelectBest::kValLoss;
  TrainingScheduler by_loss(t, 2);
  by_loss.advance();
  by_loss.record_validation(0.9, 1.0, Json::object());
  by_loss.advance();
  EXPECT_TRUE(by_loss.record_validation(0.1, 0.5, Json::object()));
  EXPECT_EQ(by_loss.best_step(), 2);
  t.select_best = SelectBest::kLast;
  TrainingScheduler last(t, 2);
  last.advance();
  last.record_validation(0.9, 0.1, Json::object());
  last.advance();
  EXPECT_TRUE(last.record_validation(0.1, 9.0, Json::object()));
  EXPECT_EQ(last.best_step(), 2);
}

TEST(TrainingScheduler, StopsOnNonFiniteValuesNamingTheStep) {
  TrainingScheduler s(options_with(1, 1), 5);
  s.advance();
  s.advance();
  EXPECT_NO_THROW(s.check_finite("loss", 1.5));
  try {
    s.check_finite("loss", std::nan(""));
    FAIL() << "expected TrainingDiverged";
  } catch (const TrainingDiverged& e) {
    EXPECT_NE(std::string(e.what()).find("at step 3"), std::string::npos) << e.what();
  }
  EXPECT_THROW(s.check_finite("gradient norm", INFINITY), TrainingDiverged);
}

TEST(TrainingScheduler, StateRoundTrip) {
  TrainingScheduler a(options_with(2, 2), 5);  // 3 batches per epoch
  for (int i = 0; i < 4; ++i) a.advance();
  a.record_validation(0.4, 1.2, Json{{"macro_f1", 0.4}});
  TrainingScheduler b(options_with(2, 2), 5);
  b.restore(a.state(), "state");
  EXPECT_EQ(b.step(), 4);
  EXPECT_EQ(b.epoch(), 1);
  EXPECT_EQ(b.batch_in_epoch(), 1);
  EXPECT_EQ(b.best_step(), 4);
  EXPECT_EQ(b.state(), a.state());
  // A checkpoint for other data is refused.
  TrainingScheduler c(options_with(2, 2), 6);
  EXPECT_THROW(c.restore(a.state(), "state"), UserError);
}

TEST(TrainingScheduler, RestoresIntoARunWithOtherEpochs) {
  TrainingScheduler a(options_with(2, 2), 5);  // 3 batches per epoch, 6 steps
  for (int i = 0; i < 6; ++i) a.advance();
  TrainingScheduler longer(options_with(4, 2), 5);
  longer.restore(a.state(), "state");
  EXPECT_EQ(longer.step(), 6);
  EXPECT_EQ(longer.total_steps(), 12);
  EXPECT_EQ(longer.saved_total_steps(), 6);
  EXPECT_TRUE(longer.keep_going());
  // A run that ends before the saved step cannot take it back.
  TrainingScheduler shorter(options_with(1, 2), 5);
  const std::string error = testing::user_error_of([&] { shorter.restore(a.state(), "state"); });
  EXPECT_NE(error.find("train.epochs at least 2"), std::string::npos) << error;
}

}  // namespace
}  // namespace cohex::train
