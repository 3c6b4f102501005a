// The degenerate-model rule (explain/degenerate.h): one label and probabilities within the
// tolerance of their means over at least three distinct pairs, and nothing less.

#include "explain/degenerate.h"

#include <gtest/gtest.h>

#include "explain/test_episode.h"

namespace cohex::explain {
namespace {

PairLabel said(double c, double e, double n) {
  PairLabel l;
  l.probs = {c, e, n};
  l.label = e >= c && e >= n ? Coherence::kE : c >= n ? Coherence::kC : Coherence::kN;
  return l;
}

// The rule at its edges; then a whole explain run of a constant classifier, whose repeated
// pairs count once.
TEST(TrustAtTheSeams, DegenerateModelIsDetectedPrecisely) {
  const PairLabel a = said(0.325, 0.350, 0.325), b = said(0.330, 0.345, 0.325),
                  c = said(0.320, 0.355, 0.325);
  Degeneracy d = label_degeneracy({a, b, c});
  EXPECT_TRUE(d.degenerate);
  EXPECT_EQ(d.inputs, 3);
  EXPECT_EQ(d.label, Coherence::kE);
  EXPECT_NEAR(d.mean[1], 0.350, 1e-12);
  EXPECT_NEAR(d.spread, 0.005, 1e-12);
  // Two pairs are too few to tell.
  EXPECT_FALSE(label_degeneracy({a, b}).degenerate);
  // One P(E) 0.03 above the others' (0.0225 above the mean of all four): it answers differently.
  EXPECT_FALSE(label_degeneracy({a, b, c, said(0.295, 0.380, 0.325)}).degenerate);
  // Within 0.02 of the mean but another label: not the same answer.
  EXPECT_FALSE(label_degeneracy({a, b, c, said(0.340, 0.330, 0.330)}).degenerate);
  EXPECT_EQ(degeneracy_warning(label_degeneracy({a, b})), "");

  const Episode ep = testdata::sample_episode();
  testdata::ConstantClassifier constant({0.325, 0.350, 0.326});
  const ExplanationResult r = explain_episode(ep, constant);
  d = model_degeneracy({&r});
  EXPECT_TRUE(d.degenerate);
  EXPECT_LT(d.inputs, r.classifications);  // the plan premise comes back in the search
  EXPECT_GE(d.inputs, kDegenerateMinInputs);
  const std::string w = degeneracy_warning(d);
  EXPECT_NE(w.find("P(⊥) 0.325, P(⊨) 0.350, P(⊭) 0.326"), std::string::npos) << w;
  EXPECT_NE(w.find("on all " + std::to_string(d.inputs) + " distinct pairs"), std::string::npos);
  EXPECT_NE(w.find("The model answers the same for every input: it has not learnt the task"),
            std::string::npos)
      << w;
  EXPECT_NE(w.find("train longer or check its data"), std::string::npos);
  // A classifier whose probabilities follow the input, on a run as long (no label is trusted,
  // so every key frame and the template are classified): not degenerate.
  class Varying : public PairClassifier {
   public:
    PairLabel classify(const std::string& premise, const std::string& hypothesis) override {
      const double e =
          0.4 + 0.5 * static_cast<double>((premise.size() + hypothesis.size()) % 7) / 7;
      return said((1 - e) / 2, e, (1 - e) / 2);
    }
  } varying;
  RefineOptions distrust;
  distrust.min_margin = 0.99;
  const ExplanationResult v = explain_episode(ep, varying, distrust);
  d = model_degeneracy({&v});
  EXPECT_GE(d.inputs, kDegenerateMinInputs);
  EXPECT_FALSE(d.degenerate);
}

}  // namespace
}  // namespace cohex::explain
