// The composition rules of the paper (Sec. III-B) with a scripted classifier: all nine
// combinations of the two pair labels, and the general form for l = 3 with early stopping.

#include "explain/compose.h"

#include <gtest/gtest.h>

#include <map>

namespace cohex::explain {
namespace {

// Labels by premise text; counts the calls.
class ScriptedClassifier : public PairClassifier {
 public:
  std::map<std::pair<std::string, std::string>, Coherence> script;
  Coherence fallback = Coherence::kN;
  int calls = 0;

  PairLabel classify(const std::string& premise, const std::string& hypothesis) override {
    ++calls;
    PairLabel out;
    auto it = script.find({premise, hypothesis});
    out.label = it == script.end() ? fallback : it->second;
    out.probs[static_cast<size_t>(out.label)] = 0.9;
    out.model_label = to_string(out.label);
    return out;
  }
};

const Coherence kAll[] = {Coherence::kC, Coherence::kE, Coherence::kN};

TEST(ComposeTest, AllNineCombinationsOfTwoPairLabels) {
  const Explanation plan{"E^pi", "plan"}, obs{"E^O", "obs"}, text{"E^t", "text"};
  for (Coherence p : kAll) {
    for (Coherence o : kAll) {
      ScriptedClassifier cls;
      cls.script[{"plan", "text"}] = p;
      cls.script[{"obs", "text"}] = o;
      Composition c = compose_graphic_text(cls, plan, obs, text);
      // ⊥ if any ⊥; ⊨ if any ⊨ and none ⊥; else ⊭.
      Coherence want = (p == Coherence::kC || o == Coherence::kC)   ? Coherence::kC
                       : (p == Coherence::kE || o == Coherence::kE) ? Coherence::kE
                                                                    : Coherence::kN;
      SCOPED_TRACE(std::string(to_string(p)) + "+" + to_string(o));
      EXPECT_EQ(c.verdict, want);
      EXPECT_EQ(c.planned, 2);
      // A ⊥ on the plan pair decides it: the observation pair is never classified.
      int want_calls = p == Coherence::kC ? 1 : 2;
      EXPECT_EQ(cls.calls, want_calls);
      EXPECT_EQ(static_cast<int>(c.classified.size()), want_calls);
      EXPECT_EQ(c.stopped_early, p == Coherence::kC);
      EXPECT_EQ(c.classified[0].premise_name, "E^pi");
      EXPECT_EQ(c.classified[0].hypothesis_name, "E^t");
    }
  }
}

TEST(ComposeTest, OrderedComparisonsArePermutationsOfTwo) {
  auto c = all_ordered_comparisons(3);
  ASSERT_EQ(c.size(), 6u);  // P(3, 2)
  // Each explanation in turn as hypothesis against the others.
  int want[6][2] = {{1, 0}, {2, 0}, {0, 1}, {2, 1}, {0, 2}, {1, 2}};
  for (int k = 0; k < 6; ++k) {
    EXPECT_EQ(c[static_cast<size_t>(k)].premise, want[k][0]);
    EXPECT_EQ(c[static_cast<size_t>(k)].hypothesis, want[k][1]);
  }
  EXPECT_EQ(all_ordered_comparisons(4).size(), 12u);
  EXPECT_TRUE(all_ordered_comparisons(1).empty());
}

TEST(ComposeTest, ThreeExplanationsStopAtTheFirstContradiction) {
  std::vector<Explanation> ex = {{"a", "A"}, {"b", "B"}, {"c", "C"}};
  {
    // No contradiction: all P(3, 2) = 6 comparisons, one ⊨ makes it ⊨.
    ScriptedClassifier cls;
    cls.script[{"C", "B"}] = Coherence::kE;
    Composition c = compose_all(cls, ex);
    EXPECT_EQ(cls.calls, 6);
    EXPECT_EQ(c.planned, 6);
    EXPECT_FALSE(c.stopped_early);
    EXPECT_EQ(c.verdict, Coherence::kE);
  }
  {
    // The third comparison (A as premise, B as hypothesis) is ⊥: three calls, not six.
    ScriptedClassifier cls;
    cls.script[{"B", "A"}] = Coherence::kE;
    cls.script[{"A", "B"}] = Coherence::kC;
    cls.script[{"A", "C"}] = Coherence::kE;  // never reached
    Composition c = compose_all(cls, ex);
    EXPECT_EQ(cls.calls, 3);
    ASSERT_EQ(c.classified.size(), 3u);
    EXPECT_EQ(c.classified[2].premise_name, "a");
    EXPECT_EQ(c.classified[2].hypothesis_name, "b");
    EXPECT_TRUE(c.stopped_early);
    EXPECT_EQ(c.verdict, Coherence::kC);
  }
  {
    // ⊥ on the very last comparison: all six made, not "stopped early".
    ScriptedClassifier cls;
    cls.script[{"B", "C"}] = Coherence::kC;
    Composition c = compose_all(cls, ex);
    EXPECT_EQ(cls.calls, 6);
    EXPECT_FALSE(c.stopped_early);
    EXPECT_EQ(c.verdict, Coherence::kC);
  }
}

TEST(ComposeTest, RejectsSelfComparisons) {
  ScriptedClassifier cls;
  EXPECT_THROW(compose_comparisons(cls, {{"a", "A"}}, {{0, 0}}), std::invalid_argument);
  EXPECT_THROW(compose_comparisons(cls, {{"a", "A"}, {"b", "B"}}, {{0, 2}}), std::invalid_argument);
  EXPECT_EQ(cls.calls, 0);
}

}  // namespace
}  // namespace cohex::explain
