// scikit-learn's allocation rule and stratified split, checked against scikit-learn 1.2.1 /
// numpy 1.24 (Debian 12's python3-sklearn) and against hand derivations.

#include "data/split.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <set>

#include "core/error.h"

namespace cohex::data {
namespace {

std::vector<int64_t> mode(std::vector<int64_t> counts, int64_t n, uint32_t seed) {
  RandomState rng(seed);
  return approximate_mode(counts, n, &rng);
}

TEST(ApproximateMode, NoTies) {
  // _approximate_mode(np.array([4, 2]), 3, 0) and ([5, 2], 4, 0) (scikit-learn's docstring).
  EXPECT_EQ(mode({4, 2}, 3, 0), (std::vector<int64_t>{2, 1}));
  EXPECT_EQ(mode({5, 2}, 4, 0), (std::vector<int64_t>{3, 1}));
  // Exact shares need no draw at all.
  RandomState rng(0), fresh(0);
  EXPECT_EQ(approximate_mode({10, 20, 30}, 6, &rng), (std::vector<int64_t>{1, 2, 3}));
  EXPECT_EQ(rng.next_uint32(), fresh.next_uint32());
}

TEST(ApproximateMode, TieBrokenByTheRng) {
  // [2, 2, 2, 1], 2 draws: shares 4/7, 4/7, 4/7, 2/7 all floor to 0; the three 4/7 tie and
  // choice([0, 1, 2], 2) = permutation(3)[:2]. With seed 0 the draws & 3 are 0 (swap 2 and 0)
  // and then & 1 is 1 (no swap): [2, 1, 0] → classes 2 and 1.
  EXPECT_EQ(mode({2, 2, 2, 1}, 2, 0), (std::vector<int64_t>{0, 1, 1, 0}));
  EXPECT_EQ(mode({2, 2, 2, 1}, 2, 42), (std::vector<int64_t>{1, 1, 0, 0}));
  EXPECT_EQ(mode({3, 3, 3}, 4, 0), (std::vector<int64_t>{1, 1, 2}));
  EXPECT_EQ(mode({3, 3, 3}, 4, 5), (std::vector<int64_t>{2, 1, 1}));
}

TEST(ApproximateMode, FullyTakenTieStillConsumesDraws) {
  // [1, 1, 1, 2, 2], 3 draws: remainders 6/7 (classes 3, 4) are both taken — choice(2, 2)
  // still shuffles — then one of the three 3/7 classes by choice(3, 1).
  EXPECT_EQ(mode({1, 1, 1, 2, 2}, 3, 0), (std::vector<int64_t>{0, 0, 1, 1, 1}));
  EXPECT_EQ(mode({1, 1, 1, 2, 2}, 3, 1), (std::vector<int64_t>{0, 1, 0, 1, 1}));
  EXPECT_EQ(mode({1, 1, 1, 2, 2}, 3, 2), (std::vector<int64_t>{0, 0, 1, 1, 1}));
  // numpy: after the call above with RandomState(0), the next raw draw is 2588848963 (the 5th).
  RandomState rng(0);
  approximate_mode({1, 1, 1, 2, 2}, 3, &rng);
  EXPECT_EQ(rng.next_uint32(), 2588848963u);
}

TEST(ApproximateMode, EmptyClassGetsNothing) {
  EXPECT_EQ(mode({10, 0, 5}, 6, 0), (std::vector<int64_t>{4, 0, 2}));
}

TEST(ApproximateMode, SumsToDraws) {
  for (uint32_t seed = 0; seed < 20; ++seed) {
    std::vector<int64_t> counts = {7, 3, 3, 11, 1};
    for (int64_t n = 0; n <= 25; ++n) {
      auto m = mode(counts, n, seed);
      int64_t sum = 0;
      for (size_t i = 0; i < m.size(); ++i) {
        sum += m[i];
        EXPECT_LE(m[i], counts[i]);
      }
      EXPECT_EQ(sum, n);
    }
  }
}

TEST(ShuffleSplitSizes, CeilForTestFloorForTrain) {
  EXPECT_EQ(shuffle_split_sizes(1420, 0.2), (std::pair<int64_t, int64_t>{1136, 284}));
  EXPECT_EQ(shuffle_split_sizes(1136, 0.1), (std::pair<int64_t, int64_t>{1022, 114}));
  EXPECT_EQ(shuffle_split_sizes(23, 0.3), (std::pair<int64_t, int64_t>{16, 7}));
  EXPECT_THROW(shuffle_split_sizes(10, 0.0), UserError);
  EXPECT_THROW(shuffle_split_sizes(10, 1.0), UserError);
  EXPECT_THROW(shuffle_split_sizes(1, 0.5), UserError);  // train would be empty
}

std::vector<std::string> letters(const std::string& s) {
  std::vector<std::string> out;
  for (char c : s) out.emplace_back(1, c);
  return out;
}

TEST(StratifiedTrainTestSplit, MatchesScikitLearn) {
  // y = list('NEECNENNECCEENNNEECENCE');
  // train_test_split(range(23), test_size=..., random_state=..., stratify=y)
  const auto y = letters("NEECNENNECCEENNNEECENCE");
  TrainTestIndices a = stratified_train_test_split(y, 0.3, 0);
  EXPECT_EQ(a.train, (std::vector<size_t>{15, 6, 1, 5, 9, 7, 4, 20, 10, 16, 12, 14, 19, 2, 11, 3}));
  EXPECT_EQ(a.test, (std::vector<size_t>{18, 21, 17, 8, 0, 13, 22}));
  TrainTestIndices b = stratified_train_test_split(y, 0.25, 5);
  EXPECT_EQ(b.train,
            (std::vector<size_t>{8, 15, 10, 14, 22, 12, 21, 4, 0, 19, 11, 9, 5, 17, 7, 3, 6}));
  EXPECT_EQ(b.test, (std::vector<size_t>{20, 18, 1, 16, 2, 13}));
}

TEST(StratifiedTrainTestSplit, PartitionsAndStratifies) {
  std::vector<std::string> y;
  for (int i = 0; i < 300; ++i) y.push_back(i % 10 < 5 ? "E" : (i % 10 < 8 ? "C" : "N"));
  TrainTestIndices s = stratified_train_test_split(y, 0.2, 3);
  ASSERT_EQ(s.test.size(), 60u);
  ASSERT_EQ(s.train.size(), 240u);
  std::set<size_t> all(s.train.begin(), s.train.end());
  all.insert(s.test.begin(), s.test.end());
  EXPECT_EQ(all.size(), 300u);
  auto count = [&](const std::vector<size_t>& rows, const std::string& label) {
    return std::count_if(rows.begin(), rows.end(), [&](size_t r) { return y[r] == label; });
  };
  EXPECT_EQ(count(s.test, "E"), 30);
  EXPECT_EQ(count(s.test, "C"), 18);
  EXPECT_EQ(count(s.test, "N"), 12);
}

TEST(StratifiedTrainTestSplit, RejectsSingletonClass) {
  try {
    stratified_train_test_split(letters("EEEENNNNC"), 0.5, 0);
    FAIL() << "expected UserError";
  } catch (const UserError& e) {
    EXPECT_NE(std::string(e.what()).find("label \"C\" has only 1 pair"), std::string::npos)
        << e.what();
  }
  EXPECT_THROW(stratified_train_test_split(letters("EENNCC"), 0.2, 0), UserError);  // 2 < 3
}

PairRecord pair(const std::string& id, const std::string& label) {
  return {id, "boil water", "plan", "p " + id, "h " + id, label};
}

TEST(PaperSplit, TwoSplitsThenTestOnlyAppended) {
  // 23 pairs labelled as in MatchesScikitLearn: the first split must be exactly a.
  const auto y = letters("NEECNENNECCEENNNEECENCE");
  PairSets sets;
  for (size_t i = 0; i < y.size(); ++i) sets.pool.push_back(pair(std::to_string(i), y[i]));
  sets.test_only = {pair("u1", "E"), pair("u2", "C")};
  SplitOptions options;
  options.test_size = 0.3;
  options.val_size = 0.25;
  PairSplit split = paper_split(sets, options);
  TrainTestIndices first = stratified_train_test_split(y, 0.3, 0);
  ASSERT_EQ(split.test.size(), first.test.size() + 2);
  for (size_t i = 0; i < first.test.size(); ++i) {
    EXPECT_EQ(split.test[i].task_id, std::to_string(first.test[i]));
  }
  EXPECT_EQ(split.test[first.test.size()].task_id, "u1");
  EXPECT_EQ(split.test.back().task_id, "u2");
  // The second split runs on the first split's train part, with a fresh RandomState(0).
  std::vector<std::string> train_labels;
  for (size_t r : first.train) train_labels.push_back(y[r]);
  TrainTestIndices second = stratified_train_test_split(train_labels, 0.25, 0);
  ASSERT_EQ(split.train.size(), second.train.size());
  ASSERT_EQ(split.val.size(), second.test.size());
  for (size_t i = 0; i < second.test.size(); ++i) {
    EXPECT_EQ(split.val[i].task_id, std::to_string(first.train[second.test[i]]));
  }
  EXPECT_EQ(split.train.size() + split.val.size() + split.test.size(), 25u);
}

TEST(TaskTypeList, TrimsAndDropsEmpty) {
  EXPECT_EQ(parse_task_type_list("make salad, warm water ,store egg"),
            (std::vector<std::string>{"make salad", "warm water", "store egg"}));
  EXPECT_TRUE(parse_task_type_list("").empty());
  EXPECT_TRUE(parse_task_type_list(" , ").empty());
}

}  // namespace
}  // namespace cohex::data
