// Data-parallel training on loopback: two ranks started by `cohex launch` train like
// one process with the global batch; a rank with another config, an incomplete environment and
// a lost rank end every rank with a clear error instead of a hang; the launcher prefixes,
// stops and propagates.

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <sstream>
#include <thread>

#include "core/file_util.h"
#include "core/json_fields.h"
#include "core/pair_record.h"
#include "model/weights.h"
#include "tests/command.h"
#include "tests/testing.h"
#include "train/distributed.h"
#include "train/test_fixtures.h"

namespace cohex::train {
namespace {
namespace fs = std::filesystem;
using testing::run_cohex;
using testing::shell_quote;

TEST(ShardOrder, IsDistributedSamplersRule) {
  const std::vector<int64_t> order = {5, 1, 4, 0, 3, 2, 6};
  // Padded to 8 by repeating the start (5), then every second position.
  EXPECT_EQ(shard_order(order, 0, 2), (std::vector<int64_t>{5, 4, 3, 6}));
  EXPECT_EQ(shard_order(order, 1, 2), (std::vector<int64_t>{1, 0, 2, 5}));
  // drop_last cuts the tail instead.
  EXPECT_EQ(shard_order(order, 1, 2, /*drop_last=*/true), (std::vector<int64_t>{1, 0, 2}));
  EXPECT_EQ(shard_order(order, 2, 3), (std::vector<int64_t>{4, 2, 1}));
}

class DistributedTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = testing::make_temp_dir("distributed");
    // 12 pairs: both the global batch of 8 and the two ranks' batches of 4 split every epoch
    // alike (8 + 4 rows; 4 + 2 per rank), so no rank needs DistributedSampler's padding.
    auto pairs = test::golden_training_pairs(test::golden_deberta());
    pairs.resize(12);
    write_pairs_tsv((dir_ / "train.tsv").string(), pairs);
  }
  void TearDown() override { fs::remove_all(dir_); }

  // Dropout off by default: each rank draws its masks from the same seed over other rows, so
  // masks could not match one process's.
  fs::path write_config(
      const std::string& name, int batch, double lr = 1e-3, int epochs = 10, double dropout = 0.0) {
    Json doc = test::tiny_config(dir_ / "train.tsv", dir_ / "train.tsv", dir_ / name);
    doc["model"]["dropout"] = dropout;
    doc["train"] = {
        {"epochs", epochs}, {"batch_size", batch}, {"learning_rate", lr},   {"seed", 3},
        {"shuffle", true},  {"threads", 1},        {"eval_every", "epoch"}, {"dist_timeout_s", 60}};
    const fs::path path = dir_ / (name + ".json");
    write_file_atomic(path, doc.dump(2));
    return path;
  }

  // The log's step rows (`evals` false) or its validation rows (true).
  static std::vector<Json> steps(const fs::path& out, bool evals = false) {
    std::vector<Json> lines;
    std::istringstream in(read_file(out / "train_log.jsonl"));
    for (std::string line; std::getline(in, line);) {
      Json j = Json::parse(line);
      if (j.contains("eval") == evals) lines.push_back(j);
    }
    return lines;
  }

  // `cohex train` as rank `rank` of 2 at `port`, in the background.
  static pid_t start_rank(int rank, int port, const fs::path& config, const fs::path& log) {
    const pid_t pid = ::fork();
    if (pid == 0) {
      ::setenv("WORLD_SIZE", "2", 1);
      ::setenv("RANK", std::to_string(rank).c_str(), 1);
      ::setenv("MASTER_ADDR", "127.0.0.1", 1);
      ::setenv("MASTER_PORT", std::to_string(port).c_str(), 1);
      const std::string cmd = "exec " + shell_quote(COHEX_BINARY) + " --quiet train --config " +
                              shell_quote(config.string()) + " > " + shell_quote(log.string()) +
                              " 2>&1";
      ::execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
      ::_exit(127);
    }
    return pid;
  }

  // The exit status of `pid` within `seconds`, or -1 (then it is killed).
  static int wait_for(pid_t pid, double seconds) {
    const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    while (std::chrono::steady_clock::now() < until) {
      int st = 0;
      if (::waitpid(pid, &st, WNOHANG) == pid) return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    ::kill(pid, SIGKILL);
    ::waitpid(pid, nullptr, 0);
    return -1;
  }

  fs::path dir_;
};

TEST_F(DistributedTest, TwoRanksTrainLikeOneProcessWithTheGlobalBatch) {
  auto one = run_cohex("--quiet train --config " + shell_quote(write_config("one", 8).string()));
  ASSERT_EQ(one.exit_code, 0) << one.output;
  auto two = run_cohex("launch --nproc 2 -- --quiet train --config " +
                       shell_quote(write_config("two", 4).string()));
  ASSERT_EQ(two.exit_code, 0) << two.output;
  const auto a = steps(dir_ / "one");
  const auto b = steps(dir_ / "two");
  ASSERT_EQ(a.size(), 20u);
  ASSERT_EQ(b.size(), a.size());
  for (size_t i = 0; i < a.size(); ++i) {
    for (const char* key : {"loss", "lr", "grad_norm", "epoch"}) {
      EXPECT_NEAR(a[i].at(key).get<double>(), b[i].at(key).get<double>(), 1e-5)
          << key << " at step " << i + 1;
    }
  }
  // Validation is sharded over the two ranks (each scores every other batch of 4) and
  // gathered; it must give what one process scoring all of it in batches of 8 gives.
  const auto va = steps(dir_ / "one", /*evals=*/true);
  const auto vb = steps(dir_ / "two", /*evals=*/true);
  ASSERT_EQ(va.size(), 10u);
  ASSERT_EQ(vb.size(), va.size());
  for (size_t i = 0; i < va.size(); ++i) {
    EXPECT_EQ(va[i].at("n"), vb[i].at("n"));
    for (const char* key : {"macro_f1", "accuracy", "loss"}) {
      EXPECT_NEAR(va[i].at(key).get<double>(), vb[i].at(key).get<double>(), 1e-5)
          << key << " of validation " << i + 1;
    }
  }
  const auto wa = model::read_safetensors(dir_ / "one/final/model.safetensors");
  const auto wb = model::read_safetensors(dir_ / "two/final/model.safetensors");
  ASSERT_EQ(wa.size(), wb.size());
  for (const auto& [name, t] : wa) {
    EXPECT_LE((t - wb.at(name)).abs().max().item<double>(), 1e-5) << name;
  }
  // Rank 0 alone wrote the folder: one log, one run_info, one metrics.json.
  EXPECT_TRUE(fs::exists(dir_ / "two/metrics.json"));
}

TEST_F(DistributedTest, ARankWithAnotherConfigEndsEveryRank) {
  const int port = 29400 + static_cast<int>(::getpid() % 500);
  const pid_t r0 = start_rank(0, port, write_config("mixed", 4, 1e-3), dir_ / "r0.log");
  const pid_t r1 = start_rank(1, port, write_config("mixed-b", 4, 2e-3), dir_ / "r1.log");
  EXPECT_EQ(wait_for(r0, 60), 2) << read_file(dir_ / "r0.log");
  EXPECT_EQ(wait_for(r1, 60), 2) << read_file(dir_ / "r1.log");
  EXPECT_NE(read_file(dir_ / "r0.log")
                .find("rank 1's config differs from rank 0's at "
                      "/train/learning_rate"),
            std::string::npos)
      << read_file(dir_ / "r0.log");
  EXPECT_FALSE(fs::exists(dir_ / "mixed/train_log.jsonl"));
}

TEST_F(DistributedTest, ALostRankEndsTheOthersWithoutAHang) {
  const int port = 29900 + static_cast<int>(::getpid() % 500);
  // Dropout on: the ranks' batches are padded to other lengths, so their generators advance
  // apart, and a resumed rank 1 must get its own generator state back, not rank 0's.
  const fs::path config = write_config("lost", 4, 1e-3, /*epochs=*/40, /*dropout=*/0.1);
  const pid_t r0 = start_rank(0, port, config, dir_ / "r0.log");
  const pid_t r1 = start_rank(1, port, config, dir_ / "r1.log");
  // Wait until training is under way (ten steps logged), then kill rank 1.
  auto logged = [&] {
    const fs::path log = dir_ / "lost/train_log.jsonl";
    return fs::exists(log) ? steps(dir_ / "lost").size() : 0u;
  };
  for (int i = 0; i < 600 && logged() < 10; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  ASSERT_GE(logged(), 10u) << read_file(dir_ / "r0.log");
  ::kill(r1, SIGKILL);
  wait_for(r1, 10);
  const auto killed = std::chrono::steady_clock::now();
  const int status = wait_for(r0, 60);
  EXPECT_NE(status, 0);
  EXPECT_NE(status, -1) << "rank 0 hung after rank 1 was killed";
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - killed).count(), 60);
  // The roll call names the rank that was lost.
  EXPECT_NE(read_file(dir_ / "r0.log").find("failed: rank 1 has stopped or is unreachable"),
            std::string::npos)
      << read_file(dir_ / "r0.log");

  // --resume continues from rank 0's last checkpoint and ends bit for bit where an
  // uninterrupted two-rank run ends.
  auto resumed = run_cohex("launch --nproc 2 -- --quiet train --config " +
                           shell_quote(config.string()) + " --resume");
  ASSERT_EQ(resumed.exit_code, 0) << resumed.output;
  auto whole = run_cohex("launch --nproc 2 -- --quiet train --config " +
                         shell_quote(write_config("whole", 4, 1e-3, /*epochs=*/40,
                                                  /*dropout=*/0.1)
                                         .string()));
  ASSERT_EQ(whole.exit_code, 0) << whole.output;
  const auto wa = model::read_safetensors(dir_ / "lost/final/model.safetensors");
  const auto wb = model::read_safetensors(dir_ / "whole/final/model.safetensors");
  ASSERT_EQ(wa.size(), wb.size());
  for (const auto& [name, t] : wa) EXPECT_TRUE(torch::equal(t, wb.at(name))) << name;
  // One process cannot continue a two-rank checkpoint.
  auto alone = run_cohex("--quiet train --config " + shell_quote(config.string()) + " --resume");
  EXPECT_EQ(alone.exit_code, 2) << alone.output;
  EXPECT_NE(alone.output.find("made by 2 process(es), this run has 1"), std::string::npos)
      << alone.output;
}

TEST(DistributedEnv, AnIncompleteEnvironmentNamesTheVariable) {
  const fs::path dir = testing::make_temp_dir("distributed-env");
  auto pairs = test::golden_training_pairs(test::golden_deberta());
  write_pairs_tsv((dir / "t.tsv").string(), pairs);
  write_file_atomic(dir / "c.json",
                    test::tiny_config(dir / "t.tsv", dir / "t.tsv", dir / "out").dump());
  for (const auto& [env, variable] : std::vector<std::pair<std::string, std::string>>{
           {"WORLD_SIZE=2 RANK=0", "MASTER_ADDR"},
           {"WORLD_SIZE=2 RANK=0 MASTER_ADDR=127.0.0.1", "MASTER_PORT"},
           {"WORLD_SIZE=2 RANK=2 MASTER_ADDR=127.0.0.1 MASTER_PORT=1", "RANK=2"},
           {"WORLD_SIZE=two RANK=0", "WORLD_SIZE=\"two\""}}) {
    auto e = testing::run_command("env -u MASTER_ADDR -u MASTER_PORT " + env + " " +
                                  shell_quote(COHEX_BINARY) + " train --config " +
                                  shell_quote((dir / "c.json").string()));
    EXPECT_EQ(e.exit_code, 2) << env << "\n" << e.output;
    EXPECT_NE(e.output.find(variable), std::string::npos) << env << "\n" << e.output;
    EXPECT_FALSE(fs::exists(dir / "out")) << env;
  }
  fs::remove_all(dir);
}

TEST(Launch, PrefixesStopsTheRestAndPropagatesTheStatus) {
  const fs::path dir = testing::make_temp_dir("launch-stop");
  const auto started = std::chrono::steady_clock::now();
  // Rank 1 fails once rank 0 has said hello (else, on a loaded machine, rank 0 could be stopped
  // before it speaks); rank 0 would sleep for a minute.
  const std::string marker = (dir / "rank0-spoke").string();
  auto r = run_cohex(
      "launch --nproc 2 --no-cohex -- sh -c 'echo hello from $RANK of $WORLD_SIZE at "
      "$MASTER_ADDR; if [ \"$RANK\" = 1 ]; then while [ ! -e " +
      marker + " ]; do sleep 0.1; done; exit 3; fi; touch " + marker + "; exec sleep 60'");
  EXPECT_EQ(r.exit_code, 3) << r.output;
  EXPECT_NE(r.output.find("[rank 0] hello from 0 of 2 at 127.0.0.1"), std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("[rank 1] hello from 1 of 2"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("rank 1 exited with status 3; stopping the other ranks"),
            std::string::npos)
      << r.output;
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count(), 30);
  fs::remove_all(dir);
}

TEST(Launch, ForwardsSignalsToEveryRank) {
  const fs::path dir = testing::make_temp_dir("launch-signal");
  const std::string script = "trap 'echo got TERM > " + (dir / "rank").string() +
                             "$RANK; exit 7' TERM; touch " + (dir / "ready").string() +
                             "$RANK; sleep 60 & wait";
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::execl(COHEX_BINARY, COHEX_BINARY, "launch", "--nproc", "2", "--no-cohex", "--", "sh", "-c",
            script.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  // Both ranks have set their trap (a loaded machine may take seconds to start them).
  for (int i = 0; i < 300 && !(fs::exists(dir / "ready0") && fs::exists(dir / "ready1")); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  ::kill(pid, SIGTERM);
  int st = 0;
  ::waitpid(pid, &st, 0);
  ASSERT_TRUE(WIFEXITED(st));
  EXPECT_EQ(WEXITSTATUS(st), 7);
  EXPECT_EQ(read_file(dir / "rank0"), "got TERM\n");
  EXPECT_EQ(read_file(dir / "rank1"), "got TERM\n");
  fs::remove_all(dir);
}

}  // namespace
}  // namespace cohex::train
