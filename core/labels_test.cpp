#include "core/labels.h"

#include <gtest/gtest.h>

namespace cohex {
namespace {

TEST(Labels, ParseAndFormat) {
  EXPECT_EQ(parse_coherence("E"), Coherence::kE);
  EXPECT_EQ(parse_coherence("N"), Coherence::kN);
  EXPECT_EQ(parse_coherence("C"), Coherence::kC);
  EXPECT_FALSE(parse_coherence("Q").has_value());
  EXPECT_FALSE(parse_coherence("e").has_value());
  EXPECT_STREQ(to_string(Coherence::kC), "C");
}

TEST(Labels, NliNamesMapCaseInsensitively) {
  EXPECT_EQ(coherence_from_label_name("ENTAILMENT"), Coherence::kE);
  EXPECT_EQ(coherence_from_label_name("Neutral"), Coherence::kN);
  EXPECT_EQ(coherence_from_label_name("contradiction"), Coherence::kC);
  EXPECT_EQ(coherence_from_label_name("c"), Coherence::kC);
  EXPECT_FALSE(coherence_from_label_name("LABEL_0").has_value());
}

// All nine combinations of two pair labels (paper Sec. III-B).
TEST(Labels, ComposeAllPairs) {
  using C = Coherence;
  const C all[] = {C::kC, C::kE, C::kN};
  for (C a : all) {
    for (C b : all) {
      C expected = (a == C::kC || b == C::kC) ? C::kC : (a == C::kE || b == C::kE) ? C::kE : C::kN;
      EXPECT_EQ(compose({a, b}), expected) << to_string(a) << to_string(b);
    }
  }
  EXPECT_EQ(compose({}), C::kN);
}

}  // namespace
}  // namespace cohex
