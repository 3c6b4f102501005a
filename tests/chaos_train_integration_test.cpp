// The CI version of scripts/chaos_train.sh: a tiny training run killed three
// times (once by a timer, twice inside the writers, COHEX_FAULT_INJECT=<n>:KILL), resumed after
// each; every checkpoint left on disk must load, and the final and best weights must be
// byte-identical to a run that was never killed. The seed fixes where the kills fall.

#include <gtest/gtest.h>

#include <string>

#include "tests/command.h"
#include "tests/testing.h"

namespace cohex {
namespace {

TEST(ChaosTrain, ThreeKillsResumeToTheSameWeights) {
  const std::string work = (testing::make_temp_dir("chaos-train") / "work").string();
  auto r = testing::run_command(
      "COHEX=" + testing::shell_quote(COHEX_BINARY) + " WORK=" + testing::shell_quote(work) + " " +
      testing::shell_quote((testing::source_dir() / "scripts/chaos_train.sh").string()) + " 3 7");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("chaos_train: 3 kills,"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find(" 0 unloadable; final and best weights identical to the uninterrupted "
                          "run: yes"),
            std::string::npos)
      << r.output;
}

}  // namespace
}  // namespace cohex
