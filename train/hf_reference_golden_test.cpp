// scripts/hf_reference.py, the Hugging Face side of `cohex bench`'s comparison, must
// itself be Hugging Face: it is run against the golden fixture that Transformers 4.27 produced
// (logits of every case and of the padded batch, and the 6-step training trajectory).

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <string>

#include "tests/command.h"

namespace cohex::testing {
namespace {

// Debian's interpreter: python3-torch is installed for it (scripts/bootstrap.sh), not for a
// pyenv or virtualenv python3 that may come first on PATH.
constexpr const char* kPython = "/usr/bin/python3";

CommandResult run_reference(const std::string& args) {
  return run_command(std::string(kPython) + " " +
                     shell_quote((source_dir() / "scripts/hf_reference.py").string()) + " " + args);
}

// The JSON object is the last line of an output (progress goes to stderr before it).
std::string last_line(const std::string& s) {
  const size_t end = s.find_last_not_of('\n');
  const size_t start = s.rfind('\n', end);
  return s.substr(start == std::string::npos ? 0 : start + 1, end + 1);
}

TEST(HfReference, ReproducesTransformersGoldenLogitsAndTrainingTrajectory) {
  const std::string golden = (fixtures_dir() / "deberta-v3-tiny.golden.json").string();
  const CommandResult r =
      run_reference("check " + shell_quote(golden) + " --cohex " + shell_quote(COHEX_BINARY));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  for (const char* what : {"cases.logits", "padded_batch.logits", "training.loss",
                           "training.grad_norm", "training.logits_after"}) {
    EXPECT_NE(r.output.find(std::string("ok   ") + what), std::string::npos)
        << what << " not checked:\n"
        << r.output;
  }
  EXPECT_EQ(r.output.find("FAIL"), std::string::npos) << r.output;
}

TEST(HfReference, BenchReportsTheFieldsCohexBenchReports) {
  const CommandResult ref = run_reference("bench --arch tiny --batch 2 --seq 16 --steps 1");
  ASSERT_EQ(ref.exit_code, 0) << ref.output;
  const CommandResult ours = run_cohex("-q bench --arch tiny --batch 2 --seq 16 --steps 1 --json");
  ASSERT_EQ(ours.exit_code, 0) << ours.output;
  const auto a = nlohmann::json::parse(last_line(ref.output));
  const auto b = nlohmann::json::parse(last_line(ours.output));
  for (const char* key : {"arch", "batch", "seq", "threads", "train_step_s", "infer_batch_s",
                          "peak_rss_mb", "openblas_coretype"}) {
    ASSERT_TRUE(a.contains(key)) << key;
    ASSERT_TRUE(b.contains(key)) << key;
  }
  EXPECT_EQ(a["arch"], b["arch"]);
  EXPECT_EQ(a["batch"], 2);
  EXPECT_EQ(a["seq"], 16);
  EXPECT_GT(a["train_step_s"].get<double>(), 0.0);
  EXPECT_GT(a["infer_batch_s"].get<double>(), 0.0);
}

TEST(HfReference, InferPadsToTheDatasetsLongestAndBatchesByLength) {
  const std::string pairs = (source_dir() / "tests/testdata/pairs-small.tsv").string();
  const std::string tokenizer = (fixtures_dir() / "deberta-v3-tiny").string();
  const CommandResult ref =
      run_reference("infer " + shell_quote(pairs) + " --tokenizer " + shell_quote(tokenizer) +
                    " --arch tiny --batch 4 --cohex " + shell_quote(COHEX_BINARY));
  ASSERT_EQ(ref.exit_code, 0) << ref.output;
  const auto j = nlohmann::json::parse(last_line(ref.output));
  // The same longest pair as cohex's data benchmark finds with the same tokenizer.
  const CommandResult ours =
      run_cohex("-q bench --arch tiny --tokenizer " + shell_quote(tokenizer) + " --infer-data " +
                shell_quote(pairs) + " --infer-batch 4 --json");
  ASSERT_EQ(ours.exit_code, 0) << ours.output;
  const auto b = nlohmann::json::parse(last_line(ours.output));
  const int rows = b["infer"]["rows"].get<int>();
  EXPECT_EQ(j["rows"], rows);
  EXPECT_EQ(j["global_length"], b["infer"]["longest"]);
  ASSERT_EQ(j["policies"].size(), 2u);
  EXPECT_EQ(j["policies"][0]["policy"], "one-at-a-time-global");
  EXPECT_EQ(j["policies"][0]["forwards"], rows);
  EXPECT_EQ(j["policies"][1]["policy"], "batched");
  EXPECT_EQ(j["policies"][1]["forwards"], (rows + 3) / 4);
  for (const auto& p : j["policies"]) EXPECT_GT(p["seconds"].get<double>(), 0.0);
}

TEST(HfReference, InferCompareScriptPrintsBothSidesAndTheirRatios) {
  const std::string script = (source_dir() / "scripts/infer_compare.sh").string();
  const std::string pairs = (source_dir() / "tests/testdata/pairs-small.tsv").string();
  const std::string tokenizer = (fixtures_dir() / "deberta-v3-tiny").string();
  const CommandResult r = run_command("COHEX=" + shell_quote(COHEX_BINARY) + " " +
                                      shell_quote(script) + " --arch tiny --batch 4 --tokenizer " +
                                      shell_quote(tokenizer) + " --split " + shell_quote(pairs));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  for (const char* row :
       {"reference   one-at-a-time-global", "reference   batched",
        "cohex       one-at-a-time-global", "cohex       one-at-a-time", "cohex       batched"}) {
    EXPECT_NE(r.output.find(row), std::string::npos) << row << " missing:\n" << r.output;
  }
  // The authors' way against itself is 1.00x by construction.
  EXPECT_NE(r.output.find("1.00x"), std::string::npos) << r.output;
  const CommandResult bad = run_command(shell_quote(script) + " --split /nonexistent.tsv");
  EXPECT_EQ(bad.exit_code, 2) << bad.output;
}

}  // namespace
}  // namespace cohex::testing
