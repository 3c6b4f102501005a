// SIGINT/SIGTERM during `experiment` and `quickstart` stop at a safe point,
// say what is on disk and how to go on, and exit 130/143 (train and pretrain: the resume tests
// in train/). A stopped experiment continues when run again; a stopped quickstart leaves no
// temporary folder.

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <thread>
#include <vector>

#include "core/file_util.h"
#include "core/json_fields.h"
#include "tests/testing.h"

namespace cohex {
namespace {
namespace fs = std::filesystem;

struct Stopped {
  int exit_code = -1;    // -1: killed by the signal rather than exiting
  std::string output;    // stderr and stdout
  bool reached = false;  // whether `ready` held before the signal was sent
};

// Runs cohex with `args`, sends `sig` once `ready()` holds (or after two minutes) and waits.
Stopped run_and_signal(const std::vector<std::string>& args,
                       const std::function<bool()>& ready,
                       int sig,
                       const fs::path& log) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    std::freopen(log.c_str(), "w", stderr);
    std::freopen(log.c_str(), "a", stdout);
    std::vector<char*> argv = {const_cast<char*>(COHEX_BINARY)};
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    ::execv(COHEX_BINARY, argv.data());
    ::_exit(127);
  }
  Stopped s;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  while (!(s.reached = ready()) && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  ::kill(pid, sig);
  int status = 0;
  ::waitpid(pid, &status, 0);
  if (WIFEXITED(status)) s.exit_code = WEXITSTATUS(status);
  s.output = read_file(log);
  return s;
}

TEST(Interrupts, ExperimentStopsBetweenStepsAndContinues) {
  const fs::path dir = testing::make_temp_dir("interrupt-experiment");
  const std::string recipe = (testing::source_dir() / "configs/train/paper.json").string();
  write_file_atomic(dir / "exp.json", Json{{"name", "int-test"},
                                           {"data", {{"split_dir", "coexp:preprocessed"}}},
                                           {"bootstrap_samples", 0},
                                           {"systems",
                                            {{{"name", "Tiny"},
                                              {"model", "deberta-v3-tiny"},
                                              {"mode", "fine-tune"},
                                              {"recipe", recipe},
                                              {"max_length", 64},
                                              {"set", {"train.epochs=1", "train.threads=1"}},
                                              {"train_data", {{"fraction", 0.2}}}}}}}
                                          .dump());
  const fs::path out = dir / "out";
  const std::vector<std::string> args = {"experiment",   (dir / "exp.json").string(),
                                         "--models-dir", testing::fixtures_dir().string(),
                                         "--out",        out.string()};
  const fs::path train_log = out / "runs" / "tiny" / "seed-0" / "train" / "train_log.jsonl";
  const Stopped s = run_and_signal(
      args, [&] { return fs::exists(train_log) && fs::file_size(train_log) > 0; }, SIGINT,
      dir / "log.txt");
  ASSERT_TRUE(s.reached) << s.output;
  ASSERT_FALSE(fs::exists(out / "results.json")) << "the run finished before the signal";
  EXPECT_EQ(s.exit_code, 130) << s.output;
  EXPECT_NE(s.output.find("experiment int-test interrupted"), std::string::npos) << s.output;
  // The advice is the command line that continues it; `experiment` has no --resume.
  EXPECT_NE(s.output.find("run the same command again to continue: `cohex experiment " +
                          (dir / "exp.json").string() + " --models-dir " +
                          testing::fixtures_dir().string() + " --out " + out.string() + "`"),
            std::string::npos)
      << s.output;
  EXPECT_EQ(s.output.find("--resume"), std::string::npos) << s.output;
  // Run again: the interrupted training resumes and the experiment finishes.
  const auto again =
      testing::run_cohex("experiment " + testing::shell_quote((dir / "exp.json").string()) +
                         " --models-dir " + testing::shell_quote(testing::fixtures_dir().string()) +
                         " --out " + testing::shell_quote(out.string()));
  ASSERT_EQ(again.exit_code, 0) << again.output;
  EXPECT_TRUE(fs::exists(out / "results.json"));
}

TEST(Interrupts, QuickstartStopsAndLeavesNoTemporaryFolder) {
  const fs::path dir = testing::make_temp_dir("interrupt-quickstart");
  const fs::path out = dir / "qs";
  const auto temporary_exists = [&] {
    for (const auto& e : fs::directory_iterator(dir)) {
      if (e.path().filename().string().find(".qs.tmp") != std::string::npos) return true;
    }
    return false;
  };
  const Stopped s = run_and_signal({"--threads", "1", "quickstart", "--out", out.string(),
                                    "--count", "150", "--epochs", "1", "--max-train-pairs", "200"},
                                   temporary_exists, SIGTERM, dir / "log.txt");
  ASSERT_TRUE(s.reached) << s.output;
  EXPECT_EQ(s.exit_code, 143) << s.output;
  EXPECT_NE(s.output.find("quickstart interrupted"), std::string::npos) << s.output;
  EXPECT_FALSE(temporary_exists());
  EXPECT_FALSE(fs::exists(out));
}

}  // namespace
}  // namespace cohex
