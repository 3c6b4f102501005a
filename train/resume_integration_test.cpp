// Crash safety of `cohex train`: SIGKILL after the first checkpoint, --resume, and the final
// weights, metrics and log equal an uninterrupted run's, bit for bit. Also: same seed → same
// log (apart from timing), another seed → another log, and a diverging run stops naming the step.

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <sstream>
#include <thread>

#include "train/test_fixtures.h"

#ifndef COHEX_BINARY
#error "COHEX_BINARY must be defined"
#endif

namespace cohex::train {
namespace {
namespace fs = std::filesystem;
using testing::run_cohex;
using testing::shell_quote;

// train_log.jsonl without the timing field.
std::vector<Json> log_without_timing(const fs::path& out) {
  std::vector<Json> lines;
  std::istringstream in(read_file(out / "train_log.jsonl"));
  for (std::string line; std::getline(in, line);) {
    Json j = Json::parse(line);
    j.erase("examples_per_s");
    lines.push_back(j);
  }
  return lines;
}

class ResumeTest : public ::testing::Test {
 protected:
  static constexpr int kEpochs = 4;  // 6 steps each: long enough to be killed mid-run

  void SetUp() override {
    dir_ = testing::make_temp_dir("train-resume");
    const Json golden = test::golden_deberta();
    auto pairs = test::golden_training_pairs(golden);
    write_pairs_tsv((dir_ / "train.tsv").string(), pairs);
    write_pairs_tsv((dir_ / "val.tsv").string(),
                    std::vector<PairRecord>(pairs.begin(), pairs.begin() + 12));
  }
  void TearDown() override { fs::remove_all(dir_); }

  // A config with dropout and shuffling on, so that the RNG state and the data position matter.
  fs::path write_config(const std::string& name, int seed) {
    Json doc = test::tiny_config(dir_ / "train.tsv", dir_ / "val.tsv", dir_ / name);
    doc["model"]["dropout"] = 0.1;
    doc["train"] = {{"epochs", kEpochs}, {"batch_size", 4},      {"learning_rate", 1e-3},
                    {"seed", seed},      {"shuffle", true},      {"eval_every", "epoch"},
                    {"threads", 1},      {"keep_checkpoints", 2}};
    fs::path path = dir_ / (name + ".json");
    write_file_atomic(path, doc.dump(2));
    return path;
  }

  static std::string train_command(const fs::path& config, const std::string& extra = "") {
    return "--quiet train --config " + shell_quote(config.string()) + extra;
  }

  // Starts `cohex --quiet train --config config` in a child process (stderr to `log` when
  // given) and returns once out/checkpoint-6 is complete (or after two minutes).
  static pid_t start_training(const fs::path& config,
                              const fs::path& out,
                              const fs::path& log = {}) {
    pid_t pid = ::fork();
    if (pid == 0) {
      std::string cfg = config.string();
      if (!log.empty()) std::freopen(log.c_str(), "w", stderr);
      ::execl(COHEX_BINARY, COHEX_BINARY, "--quiet", "train", "--config", cfg.c_str(),
              static_cast<char*>(nullptr));
      ::_exit(127);
    }
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
    while (pid > 0 && !fs::exists(out / "checkpoint-6" / "trainer_state.json") &&
           std::chrono::steady_clock::now() < deadline) {
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    return pid;
  }

  fs::path dir_;
};

TEST_F(ResumeTest, KilledAfterFirstCheckpointThenResumedIsBitIdentical) {
  const fs::path whole = write_config("whole", 0);
  const fs::path killed = write_config("killed", 0);

  auto a = run_cohex(train_command(whole));
  ASSERT_EQ(a.exit_code, 0) << a.output;

  // Start the second run and SIGKILL it as soon as its first checkpoint is complete.
  const fs::path out = dir_ / "killed";
  const pid_t pid = start_training(killed, out);
  ASSERT_GE(pid, 0);
  ::kill(pid, SIGKILL);
  int status = 0;
  ::waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status)) << "the run ended before it could be killed";
  ASSERT_TRUE(fs::exists(out / "checkpoint-6"));
  ASSERT_FALSE(fs::exists(out / "final")) << "the run finished before the kill";

  // A fresh start into the same folder is refused; --resume continues.
  auto refused = run_cohex(train_command(killed));
  EXPECT_EQ(refused.exit_code, 2) << refused.output;
  EXPECT_NE(refused.output.find("--resume"), std::string::npos) << refused.output;
  // Not --quiet: the "resuming from" status line is what is checked (-q silences it).
  auto resumed = run_cohex("train --config " + shell_quote(killed.string()) + " --resume");
  ASSERT_EQ(resumed.exit_code, 0) << resumed.output;
  EXPECT_NE(resumed.output.find("resuming from"), std::string::npos) << resumed.output;

  const fs::path full = dir_ / "whole";
  for (const char* file :
       {"final/model.safetensors", "best/model.safetensors", "metrics.json", "final/config.json"}) {
    EXPECT_EQ(test::bytes_of(full / file), test::bytes_of(out / file)) << file;
  }
  EXPECT_EQ(log_without_timing(full), log_without_timing(out));
  // No temporary leftovers; only the newest keep_checkpoints (2) checkpoints remain.
  int checkpoints = 0;
  for (const auto& e : fs::directory_iterator(out)) {
    const std::string name = e.path().filename().string();
    EXPECT_EQ(name.find(".tmp-"), std::string::npos) << name;
    if (name.rfind("checkpoint-", 0) == 0) ++checkpoints;
  }
  EXPECT_EQ(checkpoints, 2);
  EXPECT_TRUE(
      fs::exists(out / ("checkpoint-" + std::to_string(6 * kEpochs)) / "optimizer.safetensors"));
}

// Interrupts at safe points: SIGINT (and SIGTERM) stop the run after the step in progress with a
// complete checkpoint of it, say so, exit 130 (143), and --resume then gives the uninterrupted
// run's weights bit for bit.
TEST_F(ResumeTest, InterruptedRunStopsAtASafePointAndResumes) {
  const fs::path whole = write_config("whole-int", 0);
  auto a = run_cohex(train_command(whole));
  ASSERT_EQ(a.exit_code, 0) << a.output;
  for (int sig : {SIGINT, SIGTERM}) {
    SCOPED_TRACE(sig);
    const std::string name = sig == SIGINT ? "int" : "term";
    const fs::path config = write_config(name, 0);
    const fs::path out = dir_ / name;
    const fs::path log = dir_ / (name + ".log");
    const pid_t pid = start_training(config, out, log);
    ASSERT_GE(pid, 0);
    ::kill(pid, sig);
    int status = 0;
    ::waitpid(pid, &status, 0);
    ASSERT_TRUE(WIFEXITED(status)) << "killed by the signal instead of stopping";
    ASSERT_FALSE(fs::exists(out / "final")) << "the run finished before the signal";
    EXPECT_EQ(WEXITSTATUS(status), 128 + sig);
    const std::string message = read_file(log);
    EXPECT_NE(message.find("interrupted after step"), std::string::npos) << message;
    // The exact command that continues it: this one, with --resume.
    EXPECT_NE(message.find("continue with `cohex train --config " + config.string()),
              std::string::npos)
        << message;
    EXPECT_NE(message.find(" --resume`"), std::string::npos) << message;
    // The step it stopped after has a complete checkpoint (named in the message).
    int stopped_at = 0;
    for (const auto& e : fs::directory_iterator(out)) {
      const std::string f = e.path().filename().string();
      if (f.rfind("checkpoint-", 0) == 0)
        stopped_at = std::max(stopped_at, std::stoi(f.substr(11)));
    }
    EXPECT_NE(message.find("checkpoint-" + std::to_string(stopped_at)), std::string::npos)
        << message;
    auto resumed = run_cohex(train_command(config, " --resume"));
    ASSERT_EQ(resumed.exit_code, 0) << resumed.output;
    for (const char* file : {"final/model.safetensors", "best/model.safetensors"}) {
      EXPECT_EQ(test::bytes_of(dir_ / "whole-int" / file), test::bytes_of(out / file)) << file;
    }
  }
}

TEST_F(ResumeTest, ResumesFromAMidEpochCheckpoint) {
  // Checkpoints every 4 steps of 6-step epochs: checkpoint-4 is in the middle of epoch 0, so
  // resuming from it needs the data position within the epoch and the shuffled order.
  const std::string extra = " --set train.eval_every=4 --set train.keep_checkpoints=0";
  auto a = run_cohex(train_command(write_config("steps-a", 5), extra + " --set train.epochs=2"));
  ASSERT_EQ(a.exit_code, 0) << a.output;
  ASSERT_TRUE(fs::exists(dir_ / "steps-a" / "checkpoint-4"));
  ASSERT_TRUE(fs::exists(dir_ / "steps-a" / "checkpoint-12"));  // the last step is always one
  // A second folder that holds only checkpoint-4, as if the run had died right after it.
  const fs::path b = dir_ / "steps-b";
  fs::create_directories(b);
  fs::copy(dir_ / "steps-a" / "checkpoint-4", b / "checkpoint-4", fs::copy_options::recursive);
  // Not --quiet: the "resuming from …checkpoint-4" status line is checked.
  auto resumed = run_cohex("train --config " + shell_quote(write_config("steps-b", 5).string()) +
                           extra + " --set train.epochs=2 --resume");
  ASSERT_EQ(resumed.exit_code, 0) << resumed.output;
  EXPECT_NE(resumed.output.find("checkpoint-4"), std::string::npos) << resumed.output;
  EXPECT_EQ(test::bytes_of(dir_ / "steps-a" / "final" / "model.safetensors"),
            test::bytes_of(b / "final" / "model.safetensors"));
  EXPECT_EQ(test::bytes_of(dir_ / "steps-a" / "checkpoint-8" / "optimizer.safetensors"),
            test::bytes_of(b / "checkpoint-8" / "optimizer.safetensors"));
  EXPECT_EQ(log_without_timing(dir_ / "steps-a"), log_without_timing(b));
  // A changed setting is refused, naming it.
  auto changed = run_cohex(train_command(
      write_config("steps-b", 5), extra + " --set train.epochs=2 --set train.weight_decay=0.5 "
                                          "--resume"));
  EXPECT_EQ(changed.exit_code, 2) << changed.output;
  EXPECT_NE(changed.output.find("weight_decay"), std::string::npos) << changed.output;
}

TEST_F(ResumeTest, SameSeedSameLogOtherSeedOtherLog) {
  auto a = run_cohex(train_command(write_config("a", 3), " --set train.epochs=2"));
  auto b = run_cohex(train_command(write_config("b", 3), " --set train.epochs=2"));
  auto c = run_cohex(train_command(write_config("c", 4), " --set train.epochs=2"));
  ASSERT_EQ(a.exit_code, 0) << a.output;
  ASSERT_EQ(b.exit_code, 0) << b.output;
  ASSERT_EQ(c.exit_code, 0) << c.output;
  auto log_a = log_without_timing(dir_ / "a");
  EXPECT_EQ(log_a.size(), 2u * 6 + 2);  // 12 steps + 2 evaluations
  EXPECT_EQ(log_a, log_without_timing(dir_ / "b"));
  EXPECT_NE(log_a, log_without_timing(dir_ / "c"));
  // Every step line carries the documented fields.
  for (const char* key : {"step", "epoch", "loss", "lr", "grad_norm"}) {
    EXPECT_TRUE(log_a.front().contains(key)) << key;
  }
  Json metrics = read_json_file((dir_ / "a" / "metrics.json").string());
  EXPECT_TRUE(metrics.at("best").at("val").contains("macro_f1"));
  Json info = read_json_file((dir_ / "a" / "run_info.json").string());
  EXPECT_EQ(info.at("seed").get<int>(), 3);
  EXPECT_EQ(info.at("config").at("train").at("epochs").get<int>(), 2);
}

TEST_F(ResumeTest, DivergingLossStopsNamingTheStepAndKeepsCheckpoints) {
  const fs::path config = write_config("nan", 0);
  auto r = run_cohex(train_command(config,
                                   " --set train.learning_rate=1e30 --set train.max_grad_norm=0 "
                                   "--set train.eval_every=1 --set model.dropout=0"));
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("training stopped"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("at step"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir_ / "nan" / "final"));
  EXPECT_TRUE(fs::exists(dir_ / "nan" / "checkpoint-1" / "trainer_state.json")) << r.output;
}

// `train --resume` with a larger train.epochs extends a finished run as Hugging Face Trainer
// 4.27 extends one for a larger num_train_epochs: the log of the first run is kept byte for
// byte, the steps go on from its last one, and the schedule is rebuilt for the new total (18
// steps) from the checkpoint's step. The first step after the resume runs at the rate the old
// schedule gave it (0 at the end of a linear decay: Trainer restores it with the optimizer's
// param groups), every later one at learning_rate × (18 − s) / 18.
TEST(TrustAtTheSeams, ResumeWithMoreEpochsExtendsTheRun) {
  const fs::path dir = testing::make_temp_dir("train-extend");
  const auto pairs = test::golden_training_pairs(test::golden_deberta());
  write_pairs_tsv((dir / "train.tsv").string(), pairs);  // 24 rows: 6 batches of 4 per epoch
  write_pairs_tsv((dir / "val.tsv").string(),
                  std::vector<PairRecord>(pairs.begin(), pairs.begin() + 12));
  Json doc = test::tiny_config(dir / "train.tsv", dir / "val.tsv", dir / "run");
  doc["model"]["dropout"] = 0.1;
  doc["train"] = {{"epochs", 2},     {"batch_size", 4}, {"learning_rate", 1e-3},
                  {"shuffle", true}, {"threads", 1},    {"keep_checkpoints", 0}};
  const fs::path config = dir / "run.json";
  write_file_atomic(config, doc.dump(2));
  const std::string train = "--quiet train --config " + shell_quote(config.string());
  auto first = run_cohex(train);
  ASSERT_EQ(first.exit_code, 0) << first.output;
  const std::string first_log = read_file(dir / "run" / "train_log.jsonl");
  const size_t first_lines = log_without_timing(dir / "run").size();
  ASSERT_EQ(first_lines, 2u * 6 + 2);  // 12 steps and 2 validations

  auto extended = run_cohex(train + " --set train.epochs=3 --resume");
  ASSERT_EQ(extended.exit_code, 0) << extended.output;
  const std::string log = read_file(dir / "run" / "train_log.jsonl");
  EXPECT_EQ(log.substr(0, first_log.size()), first_log) << "the first run's log changed";
  const std::vector<Json> lines = log_without_timing(dir / "run");
  ASSERT_EQ(lines.size(), 3u * 6 + 3);
  long long step = 12;
  for (size_t i = first_lines; i < lines.size(); ++i) {
    const Json& line = lines[i];
    if (line.contains("eval")) {
      EXPECT_EQ(line.at("step").get<long long>(), step);
      continue;
    }
    EXPECT_EQ(line.at("step").get<long long>(), ++step);
    const long long s = step - 1;  // 0-based, as the schedule counts
    const double expected = s == 12 ? 0.0 : 1e-3 * (static_cast<double>(18 - s) / 18.0);
    EXPECT_DOUBLE_EQ(line.at("lr").get<double>(), expected) << line.dump();
    EXPECT_DOUBLE_EQ(line.at("epoch").get<double>(), static_cast<double>(step) / 6.0);
  }
  EXPECT_EQ(step, 18);
  EXPECT_EQ(lines.back().value("eval", ""), "val") << "a validation ends the extended run";
  Json metrics = read_json_file((dir / "run" / "metrics.json").string());
  EXPECT_EQ(metrics.at("steps").get<long long>(), 18);
  EXPECT_TRUE(fs::exists(dir / "run" / "checkpoint-18" / "trainer_state.json"));

  // Fewer epochs than the checkpoint has taken, or another setting, are refused.
  auto shorter = run_cohex(train + " --set train.epochs=1 --resume");
  EXPECT_EQ(shorter.exit_code, 2) << shorter.output;
  EXPECT_NE(shorter.output.find("train.epochs at least 3"), std::string::npos) << shorter.output;
  auto changed = run_cohex(train + " --set train.epochs=4 --set train.weight_decay=0.5 --resume");
  EXPECT_EQ(changed.exit_code, 2) << changed.output;
  EXPECT_NE(changed.output.find("weight_decay"), std::string::npos) << changed.output;
}

}  // namespace
}  // namespace cohex::train
