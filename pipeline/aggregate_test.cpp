// The paired bootstrap of a macro-F1 difference (results.md's "Effect against" table).

#include "pipeline/aggregate.h"

#include <gtest/gtest.h>

#include <cmath>

namespace cohex::pipeline {
namespace {

constexpr Coherence C = Coherence::kC, E = Coherence::kE, N = Coherence::kN;

TEST(BootstrapDifference, IdenticalSystemsDifferByNothing) {
  const std::vector<Coherence> gold = {C, E, N, C, E, N, N, E};
  const std::vector<std::vector<Coherence>> a = {{C, E, N, N, E, N, C, E}};
  const auto ci = bootstrap_macro_f1_difference(gold, a, a, {}, 200);
  EXPECT_EQ(ci.first, 0.0);
  EXPECT_EQ(ci.second, 0.0);
}

TEST(BootstrapDifference, APerfectSystemBeatsAWrongOneOnEveryResample) {
  const std::vector<Coherence> gold = {C, E, N, C, E, N, N, E, C, N};
  const std::vector<std::vector<Coherence>> wrong = {{E, N, C, E, N, C, C, N, E, C}};
  const std::vector<std::vector<Coherence>> right = {gold};
  const auto ci = bootstrap_macro_f1_difference(gold, wrong, right, {}, 200);
  EXPECT_GT(ci.first, 0.5);
  EXPECT_LE(ci.second, 1.0);
  // Reversed, the interval is mirrored.
  const auto back = bootstrap_macro_f1_difference(gold, right, wrong, {}, 200);
  EXPECT_LT(back.second, -0.5);
}

TEST(BootstrapDifference, TheMaskKeepsOnlyItsExamples) {
  // The systems differ only on the last two examples; with those masked out they agree.
  const std::vector<Coherence> gold = {C, E, N, C, E, N};
  const std::vector<std::vector<Coherence>> a = {{C, E, N, C, E, N}};
  const std::vector<std::vector<Coherence>> b = {{C, E, N, C, N, E}};
  const auto masked =
      bootstrap_macro_f1_difference(gold, a, b, {true, true, true, true, false, false}, 100);
  EXPECT_EQ(masked.first, 0.0);
  EXPECT_EQ(masked.second, 0.0);
  const auto all = bootstrap_macro_f1_difference(gold, a, b, {}, 100);
  EXPECT_LT(all.first, 0.0);
  // No kept example, no sample or no run: no interval.
  EXPECT_TRUE(std::isnan(
      bootstrap_macro_f1_difference(gold, a, b, std::vector<bool>(6, false), 100).first));
  EXPECT_TRUE(std::isnan(bootstrap_macro_f1_difference(gold, a, b, {}, 0).first));
  EXPECT_TRUE(std::isnan(bootstrap_macro_f1_difference(gold, {}, b, {}, 100).first));
}

}  // namespace
}  // namespace cohex::pipeline
