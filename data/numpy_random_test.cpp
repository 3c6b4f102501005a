// numpy's legacy RandomState, checked against values printed by numpy 1.24 (Debian 12's
// python3-numpy): np.random.RandomState(seed).<call>.

#include "data/numpy_random.h"

#include <gtest/gtest.h>

namespace cohex::data {
namespace {

TEST(RandomState, RawStreamMatchesNumpy) {
  // RandomState(0).randint(0, 2**32, size=5, dtype=np.uint64)
  RandomState rng(0);
  const uint32_t expected[] = {2357136044u, 2546248239u, 3071714933u, 3626093760u, 2588848963u};
  for (uint32_t e : expected) EXPECT_EQ(rng.next_uint32(), e);
}

TEST(RandomState, PermutationMatchesNumpy) {
  RandomState rng0(0);
  EXPECT_EQ(rng0.permutation(10), (std::vector<int64_t>{2, 8, 4, 9, 1, 6, 7, 3, 0, 5}));
  RandomState rng42(42);
  EXPECT_EQ(rng42.permutation(7), (std::vector<int64_t>{0, 1, 5, 2, 4, 3, 6}));
  // RandomState(7).permutation(1000)[:8]: masks of 10 bits with rejection above i.
  RandomState rng7(7);
  std::vector<int64_t> p = rng7.permutation(1000);
  EXPECT_EQ(std::vector<int64_t>(p.begin(), p.begin() + 8),
            (std::vector<int64_t>{778, 334, 271, 802, 216, 408, 812, 94}));
}

TEST(RandomState, PermutationOfValuesShufflesLikeAnArray) {
  // RandomState(1).permutation(['a', 'b', 'c', 'd', 'e'])
  RandomState rng(1);
  EXPECT_EQ(rng.permutation(std::vector<std::string>{"a", "b", "c", "d", "e"}),
            (std::vector<std::string>{"c", "b", "e", "a", "d"}));
}

TEST(RandomState, ChoiceWithoutReplacementIsPermutationPrefix) {
  // RandomState(3).choice(5, size=2, replace=False) == [3, 4]
  RandomState rng(3);
  EXPECT_EQ(rng.choice_without_replacement(5, 2), (std::vector<int64_t>{3, 4}));
  // RandomState(3).choice([10, 20, 30, 40, 50], size=5, replace=False) == [40, 50, 20, 10, 30]:
  // indices 3, 4, 1, 0, 2 — the same draws, all of them consumed.
  RandomState again(3);
  EXPECT_EQ(again.choice_without_replacement(5, 5), (std::vector<int64_t>{3, 4, 1, 0, 2}));
}

TEST(RandomState, IntervalOfZeroConsumesNothing) {
  RandomState a(0), b(0);
  EXPECT_EQ(a.random_interval(0), 0u);
  EXPECT_EQ(a.next_uint32(), b.next_uint32());
}

TEST(RandomState, IntervalRejectsAboveMax) {
  // max = 2: mask 3; RandomState(0)'s draws & 3 are 0, 3, 1, ... so the 3 is rejected.
  RandomState rng(0);
  EXPECT_EQ(rng.random_interval(2), 0u);  // 2357136044 & 3 = 0
  EXPECT_EQ(rng.random_interval(2), 1u);  // 2546248239 & 3 = 3 (rejected), 3071714933 & 3 = 1
  RandomState check(0);
  for (int i = 0; i < 3; ++i) check.next_uint32();
  EXPECT_EQ(rng.next_uint32(), check.next_uint32());
}

TEST(RandomState, WideIntervalUsesSixtyFourBitDraws) {
  // RandomState(0).randint(0, 2**40, size=3, dtype=np.uint64): legacy masked 64-bit draws.
  RandomState rng(0);
  const uint64_t max = (uint64_t{1} << 40) - 1;
  EXPECT_EQ(rng.random_interval(max), 741280623151ull);
  EXPECT_EQ(rng.random_interval(max), 506137267392ull);
  EXPECT_EQ(rng.random_interval(max), 291447657211ull);
}

}  // namespace
}  // namespace cohex::data
