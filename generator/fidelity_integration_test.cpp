// Generator fidelity on the authors' CounterFactual file: it covers itself,
// `cohex data compare` reports it, and the authors' explanation templates must give exactly the
// skeletons of their file. Integration: these read ../shared/coexp (seconds), the hand-made
// cases are fidelity_test.cpp.

#include <gtest/gtest.h>

#include <map>
#include <set>

#include "data/dataset.h"
#include "generator/failures.h"
#include "generator/fidelity.h"
#include "generator/generator.h"
#include "tests/testing.h"

namespace cohex::generator {

using data::failure_family;
using data::read_triplets_json;
using rules::Pred;
namespace {

const std::vector<Triplet>& authors() {
  static const std::vector<Triplet> cf =
      read_triplets_json((testing::coexp_dir() / "CounterFactual_generated.json").string());
  return cf;
}

TEST(Fidelity, TheAuthorsFileCoversItself) {
  FidelityReport r = compare_datasets(authors(), authors(), "cf", "cf");
  const FamilyCoverage& all = r.coverage.back();
  EXPECT_EQ(all.explanations, 620);
  EXPECT_EQ(all.explanations_covered, 620);
  EXPECT_EQ(all.plan_steps_covered, all.plan_steps);
  EXPECT_EQ(all.observations_covered, all.observations);
}

TEST(Fidelity, CompareCommand) {
  const std::string cf = (testing::coexp_dir() / "CounterFactual_generated.json").string();
  auto r = testing::run_cohex("data compare --json --reference " + testing::shell_quote(cf) + " " +
                              testing::shell_quote(cf));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("\"explanations_share\": 1.0"), std::string::npos) << r.output;
  auto bad =
      testing::run_cohex("data compare --reference /no/such.json " + testing::shell_quote(cf));
  EXPECT_EQ(bad.exit_code, 2) << bad.output;
  EXPECT_NE(bad.output.find("/no/such.json"), std::string::npos) << bad.output;
}

// A skeleton with every plan step ("<act> <obj>", "<act> <obj> on <obj>") as one slot: the
// template of a sentence, whatever kinds of action fill it.
std::string step_template(std::string s) {
  for (const char* prep : {" on <obj>", " in <obj>", " into <obj>"}) {
    for (size_t at; (at = s.find(std::string("<act> <obj>") + prep)) != std::string::npos;) {
      s.replace(at, 11 + std::string(prep).size(), "<act> <obj>");
    }
  }
  return s;
}

// explain_authors must speak the authors' language: every explanation it writes has the
// template of some explanation of the same family in their file (which kinds of action fill
// a missing or wrong-order template is the injection's business, measured by the fidelity
// report).
TEST(Fidelity, AuthorsTemplatesGiveTheAuthorsSkeletons) {
  GeneratorConfig c = read_generator_config(
      (testing::source_dir() / "configs" / "datagen" / "paper-cf.json").string());
  c.authors_phrasing_share = 1.0;
  c.count = 300;
  std::vector<TaskSpec> lib = read_generator_library(c);
  GenerationReport rep;
  std::vector<GeneratedRecord> records = generate(c, lib, nullptr, &rep);
  ASSERT_GT(records.size(), 200u);
  std::vector<Triplet> generated = triplets_of(records);
  SkeletonLexicon lex = skeleton_lexicon({&authors(), &generated});
  std::map<std::string, std::set<std::string>> theirs;
  for (const Triplet& t : authors()) {
    theirs[failure_family(t.task_id).value()].insert(
        step_template(sentence_skeleton(t.explanation, lex)));
  }
  std::map<std::string, int> authors_worded;
  for (const GeneratedRecord& r : records) {
    if (r.explanation_phrasing.find("/authors-") == std::string::npos) {
      // Only occupied receptacles fall back to cohex's wording (the authors have none).
      EXPECT_EQ(r.injection.claim.pred, Pred::kOccupied) << r.triplet.explanation;
      continue;
    }
    const std::string family = failure_family(r.triplet.task_id).value();
    ++authors_worded[family];
    EXPECT_TRUE(theirs[family].count(step_template(sentence_skeleton(r.triplet.explanation, lex))))
        << family << ": " << r.triplet.explanation;
  }
  EXPECT_GE(authors_worded.size(), 9u);
}

}  // namespace
}  // namespace cohex::generator
