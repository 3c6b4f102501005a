// Metrics against hand-computed values and against scikit-learn's own output (golden file made
// by scripts/make_sklearn_golden.py).

#include "eval/metrics.h"

#include <gtest/gtest.h>

#include <stdexcept>

#include "core/json_fields.h"
#include "tests/testing.h"

namespace cohex::eval {
namespace {

std::vector<Coherence> labels(const std::string& letters) {
  std::vector<Coherence> out;
  for (char ch : letters) out.push_back(*parse_coherence(std::string(1, ch)));
  return out;
}

constexpr double kExact = 1e-15;

TEST(Metrics, HandComputedSmallCase) {
  // gold CCEENNNE vs predicted CENENNCE; confusion by hand:
  //        C E N
  //   C  [ 1 1 0 ]
  //   E  [ 0 2 1 ]
  //   N  [ 1 0 2 ]
  Metrics m = compute_metrics(labels("CCEENNNE"), labels("CENENNCE"));
  ConfusionMatrix expected = {{{1, 1, 0}, {0, 2, 1}, {1, 0, 2}}};
  EXPECT_EQ(m.confusion, expected);
  EXPECT_EQ(m.n, 8);
  EXPECT_NEAR(m.accuracy, 5.0 / 8.0, kExact);
  EXPECT_NEAR(m.of(Coherence::kC).precision, 0.5, kExact);
  EXPECT_NEAR(m.of(Coherence::kC).recall, 0.5, kExact);
  EXPECT_NEAR(m.of(Coherence::kC).f1, 0.5, kExact);
  EXPECT_EQ(m.of(Coherence::kC).support, 2);
  for (Coherence c : {Coherence::kE, Coherence::kN}) {
    EXPECT_NEAR(m.of(c).precision, 2.0 / 3.0, kExact);
    EXPECT_NEAR(m.of(c).recall, 2.0 / 3.0, kExact);
    EXPECT_NEAR(m.of(c).f1, 2.0 / 3.0, kExact);
    EXPECT_EQ(m.of(c).support, 3);
  }
  EXPECT_NEAR(m.macro_f1, 11.0 / 18.0, kExact);
  EXPECT_NEAR(m.weighted_f1, 5.0 / 8.0, kExact);
}

TEST(Metrics, ClassNeverPredictedHasPrecisionAndF1Zero) {
  // C occurs twice in gold but is never predicted: precision 0/0 -> 0, recall 0, F1 0.
  Metrics m = compute_metrics(labels("CCEENN"), labels("EEENNN"));
  EXPECT_EQ(m.of(Coherence::kC).precision, 0.0);
  EXPECT_EQ(m.of(Coherence::kC).recall, 0.0);
  EXPECT_EQ(m.of(Coherence::kC).f1, 0.0);
  EXPECT_EQ(m.of(Coherence::kC).support, 2);
  // E: TP 1, predicted 3, gold 2 -> P 1/3, R 1/2, F1 2/5. N: TP 2, predicted 3, gold 2 ->
  // P 2/3, R 1, F1 4/5.
  EXPECT_NEAR(m.of(Coherence::kE).precision, 1.0 / 3.0, kExact);
  EXPECT_NEAR(m.of(Coherence::kE).recall, 0.5, kExact);
  EXPECT_NEAR(m.of(Coherence::kE).f1, 0.4, kExact);
  EXPECT_NEAR(m.of(Coherence::kN).precision, 2.0 / 3.0, kExact);
  EXPECT_NEAR(m.of(Coherence::kN).recall, 1.0, kExact);
  EXPECT_NEAR(m.of(Coherence::kN).f1, 0.8, kExact);
  // The never-predicted class still counts in the macro average: (0 + 0.4 + 0.8) / 3.
  EXPECT_NEAR(m.macro_f1, 0.4, kExact);
  EXPECT_NEAR(m.weighted_f1, (0.4 * 2 + 0.8 * 2) / 6.0, kExact);
  EXPECT_NEAR(m.accuracy, 0.5, kExact);
}

TEST(Metrics, ClassAbsentFromGoldHasRecallZero) {
  // E never occurs in gold but is predicted twice: recall 0/0 -> 0, precision 0, support 0,
  // and its F1 of 0 weighs nothing in weighted F1.
  Metrics m = compute_metrics(labels("CCNNN"), labels("CENEN"));
  EXPECT_EQ(m.of(Coherence::kE).support, 0);
  EXPECT_EQ(m.of(Coherence::kE).recall, 0.0);
  EXPECT_EQ(m.of(Coherence::kE).precision, 0.0);
  EXPECT_EQ(m.of(Coherence::kE).f1, 0.0);
  // C: P 1/1, R 1/2 -> F1 2/3. N: P 2/2, R 2/3 -> F1 4/5.
  EXPECT_NEAR(m.of(Coherence::kC).f1, 2.0 / 3.0, kExact);
  EXPECT_NEAR(m.of(Coherence::kN).f1, 0.8, kExact);
  EXPECT_NEAR(m.weighted_f1, (2.0 / 3.0 * 2 + 0.8 * 3) / 5.0, kExact);
  EXPECT_NEAR(m.macro_f1, (2.0 / 3.0 + 0.8) / 3.0, kExact);
}

TEST(Metrics, PerfectAndAllWrong) {
  Metrics perfect = compute_metrics(labels("CENNE"), labels("CENNE"));
  EXPECT_EQ(perfect.accuracy, 1.0);
  EXPECT_EQ(perfect.macro_f1, 1.0);
  EXPECT_EQ(perfect.weighted_f1, 1.0);
  Metrics wrong = compute_metrics(labels("CEN"), labels("ENC"));
  EXPECT_EQ(wrong.accuracy, 0.0);
  EXPECT_EQ(wrong.macro_f1, 0.0);
  for (const ClassMetrics& c : wrong.per_class) EXPECT_EQ(c.support, 1);
}

TEST(Metrics, EmptyInputIsAllZero) {
  Metrics m = compute_metrics({}, {});
  EXPECT_EQ(m.n, 0);
  EXPECT_EQ(m.accuracy, 0.0);
  EXPECT_EQ(m.macro_f1, 0.0);
  EXPECT_EQ(m.weighted_f1, 0.0);
}

TEST(Metrics, LengthMismatchThrows) {
  EXPECT_THROW(compute_metrics(labels("CE"), labels("C")), std::invalid_argument);
}

TEST(Metrics, MatchesScikitLearnGolden) {
  Json doc =
      read_json_file((cohex::testing::source_dir() / "eval/testdata/sklearn_report.json").string());
  ASSERT_GE(doc.at("cases").size(), 5u);
  constexpr double kTol = 1e-12;
  for (const Json& c : doc.at("cases")) {
    SCOPED_TRACE(c.at("name").get<std::string>());
    Metrics m = compute_metrics(labels(c.at("gold").get<std::string>()),
                                labels(c.at("predicted").get<std::string>()));
    const Json& r = c.at("report");
    EXPECT_EQ(m.n, r.at("n").get<long long>());
    EXPECT_NEAR(m.accuracy, r.at("accuracy").get<double>(), kTol);
    EXPECT_NEAR(m.macro_f1, r.at("macro_f1").get<double>(), kTol);
    EXPECT_NEAR(m.weighted_f1, r.at("weighted_f1").get<double>(), kTol);
    for (Coherence k : {Coherence::kC, Coherence::kE, Coherence::kN}) {
      SCOPED_TRACE(to_string(k));
      const Json& pc = r.at("per_class").at(to_string(k));
      EXPECT_NEAR(m.of(k).precision, pc.at("precision").get<double>(), kTol);
      EXPECT_NEAR(m.of(k).recall, pc.at("recall").get<double>(), kTol);
      EXPECT_NEAR(m.of(k).f1, pc.at("f1").get<double>(), kTol);
      EXPECT_EQ(m.of(k).support, pc.at("support").get<long long>());
    }
    ASSERT_EQ(r.at("confusion").at("labels"), Json({"C", "E", "N"}));
    const Json& matrix = r.at("confusion").at("matrix");
    for (int g = 0; g < kNumCoherence; ++g) {
      for (int p = 0; p < kNumCoherence; ++p) {
        EXPECT_EQ(m.confusion[g][p], matrix.at(g).at(p).get<long long>()) << g << "," << p;
      }
    }
  }
}

}  // namespace
}  // namespace cohex::eval
