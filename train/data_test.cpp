// group_by_length against Hugging Face's LengthGroupedSampler rule, worked by hand.

#include "train/data.h"

#include <gtest/gtest.h>

#include <algorithm>

namespace cohex::train {
namespace {

EncodedSplit split_of_lengths(const std::vector<size_t>& lengths) {
  EncodedSplit s;
  for (size_t n : lengths) {
    model::Encoding e;
    e.input_ids.assign(n, 5);
    s.encodings.push_back(e);
  }
  return s;
}

TEST(GroupByLength, SortsMegaBatchesAndPutsTheLongestFirst) {
  // 16 rows, batch 2: m = min(16 / 8, 50) = 2, so mega-batches of 4 rows, each sorted longest
  // first (stable): [1 3 0 2] [6 7 4 5] [9 10 8 11] [12 13 14 15]; the longest row (9, 10
  // tokens) then swaps with the first (row 1).
  const EncodedSplit s = split_of_lengths({3, 9, 1, 7, 2, 2, 8, 5, 4, 10, 6, 1, 5, 3, 3, 2});
  std::vector<int64_t> order(16);
  for (int64_t i = 0; i < 16; ++i) order[static_cast<size_t>(i)] = i;
  const std::vector<int64_t> expected = {9, 3, 0, 2, 6, 7, 4, 5, 1, 10, 8, 11, 12, 13, 14, 15};
  EXPECT_EQ(group_by_length(order, s, 2), expected);
}

TEST(GroupByLength, KeepsEveryRowOnceForAnyOrder) {
  const EncodedSplit s = split_of_lengths({4, 4, 1, 9, 2, 7, 7});
  const std::vector<int64_t> order = epoch_order(7, /*shuffle=*/true, /*seed=*/3, /*epoch=*/1);
  std::vector<int64_t> grouped = group_by_length(order, s, 8);  // m = 1: one mega-batch
  EXPECT_EQ(grouped.front(), 3);                                // the longest row first
  std::sort(grouped.begin(), grouped.end());
  EXPECT_EQ(grouped, (std::vector<int64_t>{0, 1, 2, 3, 4, 5, 6}));
  EXPECT_TRUE(group_by_length({}, s, 2).empty());
}

}  // namespace
}  // namespace cohex::train
