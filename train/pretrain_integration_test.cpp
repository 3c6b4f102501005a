// `cohex pretrain` end to end on a tiny DeBERTa-v3 and a small corpus: the loss
// falls; SIGKILL after the first checkpoint, --resume, and the final weights and log equal an
// uninterrupted run's bit for bit; final/ is a model.init for `cohex train`; bad input exits 2
// naming the file and record and leaves no output folder.

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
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

class PretrainTest : public ::testing::Test {
 public:
  void SetUp() override {
    dir_ = testing::make_temp_dir("pretrain");
    const Json golden = test::golden_deberta();
    pairs_ = test::golden_training_pairs(golden);
    write_pairs_tsv((dir_ / "pairs.tsv").string(), pairs_);
    // Plain-text examples too: each pair's texts on their own lines.
    std::string text;
    for (const PairRecord& p : pairs_) text += p.premise + "\n" + p.hypothesis + "\n";
    write_file_atomic(dir_ / "texts.txt", text);
    // The tiny fixture's architecture with dropout, so that the RNG state matters on resume.
    Json arch = read_json_file((testing::fixtures_dir() / "deberta-v3-tiny/config.json").string());
    arch.erase("id2label");
    arch.erase("label2id");
    arch["hidden_dropout_prob"] = 0.1;
    arch["attention_probs_dropout_prob"] = 0.1;
    write_file_atomic(dir_ / "arch.json", arch.dump(2));
  }
  void TearDown() override { fs::remove_all(dir_); }

  fs::path write_config(const std::string& name,
                        int epochs,
                        const Json& train_extra = {},
                        const std::string& objective = "mlm") {
    Json doc;
    doc["model"] = {{"init", (dir_ / "arch.json").string()},
                    {"tokenizer", (testing::fixtures_dir() / "deberta-v3-tiny").string()},
                    {"max_length", 64}};
    doc["corpus"] = {{"files", {(dir_ / "pairs.tsv").string(), (dir_ / "texts.txt").string()}},
                     {"val_fraction", 0.2}};
    doc["objective"] = {{"type", objective}};
    doc["train"] = {{"epochs", epochs},     {"batch_size", 4}, {"learning_rate", 3e-3},
                    {"eval_every", 8},      {"threads", 1},    {"seed", 3},
                    {"keep_checkpoints", 2}};
    for (auto it = train_extra.begin(); it != train_extra.end(); ++it) {
      doc["train"][it.key()] = it.value();
    }
    doc["output_dir"] = (dir_ / name).string();
    fs::path path = dir_ / (name + ".json");
    write_file_atomic(path, doc.dump(2));
    return path;
  }

  static std::vector<Json> log_lines(const fs::path& out, bool drop_timing) {
    std::vector<Json> lines;
    std::istringstream in(read_file(out / "train_log.jsonl"));
    for (std::string line; std::getline(in, line);) {
      Json j = Json::parse(line);
      if (drop_timing) {
        j.erase("examples_per_s");
        j.erase("tokens_per_s");
      }
      lines.push_back(j);
    }
    return lines;
  }

  const fs::path& dir() const { return dir_; }

  // One epoch of `cohex train` on the golden pairs from `init` (not --quiet: the head note and
  // the load warnings are what the callers read).
  testing::CommandResult finetune_from(const fs::path& init) {
    write_pairs_tsv((dir_ / "val.tsv").string(),
                    std::vector<PairRecord>(pairs_.begin(), pairs_.begin() + 6));
    Json ft = test::tiny_config(dir_ / "pairs.tsv", dir_ / "val.tsv", dir_ / "ft");
    ft["model"]["init"] = init.string();
    ft["train"]["epochs"] = 1;
    write_file_atomic(dir_ / "ft.json", ft.dump(2));
    return run_cohex("train --config " + shell_quote((dir_ / "ft.json").string()));
  }

 protected:
  fs::path dir_;
  std::vector<PairRecord> pairs_;
};

TEST_F(PretrainTest, LossFallsAndTheFinalFolderIsATrainInit) {
  const fs::path config = write_config("run", 12);
  auto r = run_cohex("--quiet pretrain --config " + shell_quote(config.string()));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const fs::path out = dir_ / "run";
  std::vector<double> val_loss;
  for (const Json& j : log_lines(out, false)) {
    if (j.contains("eval")) {
      val_loss.push_back(j.at("loss").get<double>());
      EXPECT_TRUE(j.contains("accuracy") && j.contains("masked_tokens")) << j.dump();
    } else {
      EXPECT_GT(j.at("tokens_per_s").get<double>(), 0.0) << j.dump();
    }
  }
  ASSERT_GE(val_loss.size(), 3u);
  // From ln(407) ≈ 6.0 at random: a clear fall, not noise.
  EXPECT_LT(val_loss.back(), val_loss.front() - 1.0) << r.output;
  const Json final_config = read_json_file((out / "final/config.json").string());
  EXPECT_EQ(final_config.at("architectures"), Json::array({"DebertaV2ForMaskedLM"}));
  EXPECT_TRUE(fs::exists(out / "final/spm.model"));
  const Json metrics = read_json_file((out / "metrics.json").string());
  EXPECT_GT(metrics.at("train_tokens").get<int64_t>(), 0);

  // The pre-trained encoder starts a fine-tuning run (fresh head, deberta.* weights loaded).
  auto t = finetune_from(out / "final");
  ASSERT_EQ(t.exit_code, 0) << t.output;
  EXPECT_NE(t.output.find("fresh 3-way head"), std::string::npos) << t.output;
  EXPECT_EQ(t.output.find("deberta.embeddings"), std::string::npos)
      << "an encoder weight was not loaded: " << t.output;
}

TEST_F(PretrainTest, RtdLossesFallAndTheDiscriminatorIsATrainInit) {
  const fs::path config = write_config("rtd", 12, {}, "rtd");
  auto r = run_cohex("--quiet pretrain --config " + shell_quote(config.string()));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const fs::path out = dir_ / "rtd";
  std::vector<Json> val;
  for (const Json& j : log_lines(out, false)) {
    if (j.contains("eval")) val.push_back(j);
    if (!j.contains("eval")) EXPECT_TRUE(j.contains("mlm_loss") && j.contains("rtd_loss"));
  }
  ASSERT_GE(val.size(), 3u);
  EXPECT_LT(val.back().at("mlm_loss").get<double>(),
            val.front().at("mlm_loss").get<double>() - 1.0);
  EXPECT_LT(val.back().at("loss").get<double>(), val.front().at("loss").get<double>());
  EXPECT_EQ(read_json_file((out / "final/config.json").string()).at("architectures"),
            Json::array({"DebertaV2Model"}));

  auto t = finetune_from(out / "final");
  ASSERT_EQ(t.exit_code, 0) << t.output;
  EXPECT_NE(t.output.find("fresh 3-way head"), std::string::npos) << t.output;
  EXPECT_EQ(t.output.find("deberta.embeddings"), std::string::npos) << t.output;
  EXPECT_EQ(t.output.find("deberta.encoder"), std::string::npos) << t.output;
}

// Both objectives: MLM (one model) and RTD (generator, discriminator and E_Δ in the checkpoint).
void kill_and_resume(PretrainTest* t, const std::string& objective) {
  const fs::path whole = t->write_config("whole", 10, {}, objective);
  const fs::path killed = t->write_config("killed", 10, {}, objective);
  const fs::path& dir_ = t->dir();
  auto a = run_cohex("--quiet pretrain --config " + shell_quote(whole.string()));
  ASSERT_EQ(a.exit_code, 0) << a.output;

  const fs::path out = dir_ / "killed";
  pid_t pid = ::fork();
  if (pid == 0) {
    const std::string cfg = killed.string();
    ::execl(COHEX_BINARY, COHEX_BINARY, "--quiet", "pretrain", "--config", cfg.c_str(),
            static_cast<char*>(nullptr));
    ::_exit(127);
  }
  ASSERT_GT(pid, 0);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  while (!fs::exists(out / "checkpoint-8" / "trainer_state.json") &&
         std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  ::kill(pid, SIGKILL);
  int status = 0;
  ::waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status)) << "the run ended before it could be killed";
  ASSERT_FALSE(fs::exists(out / "final")) << "the run finished before the kill";

  auto resumed = run_cohex("pretrain --config " + shell_quote(killed.string()) + " --resume");
  ASSERT_EQ(resumed.exit_code, 0) << resumed.output;
  EXPECT_NE(resumed.output.find("resuming from"), std::string::npos) << resumed.output;
  EXPECT_EQ(test::bytes_of(out / "final/model.safetensors"),
            test::bytes_of(dir_ / "whole/final/model.safetensors"));
  EXPECT_EQ(PretrainTest::log_lines(out, true), PretrainTest::log_lines(dir_ / "whole", true));
}

TEST_F(PretrainTest, MlmKilledAfterTheFirstCheckpointThenResumedIsBitIdentical) {
  kill_and_resume(this, "mlm");
}

TEST_F(PretrainTest, RtdKilledAfterTheFirstCheckpointThenResumedIsBitIdentical) {
  kill_and_resume(this, "rtd");
  const fs::path out = dir() / "killed";
  EXPECT_TRUE(fs::exists(out / "final/generator/model.safetensors"));
  EXPECT_TRUE(fs::exists(out / "final/rtd_state.safetensors"));
  EXPECT_EQ(test::bytes_of(out / "final/generator/model.safetensors"),
            test::bytes_of(dir() / "whole/final/generator/model.safetensors"));
}

TEST_F(PretrainTest, HeldOutTaskTypesAndBadSettingsExitTwoWritingNothing) {
  PairRecord unseen = pairs_[0];
  unseen.task_type = "warm water";
  unseen.task_id = "warmWater-1";
  write_pairs_tsv((dir_ / "pairs.tsv").string(), {pairs_[1], unseen});
  const fs::path config = write_config("bad", 1);
  auto r = run_cohex("pretrain --config " + shell_quote(config.string()));
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("pairs.tsv: record 2 (warmWater-1)"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir_ / "bad"));

  const fs::path smoothing = write_config("smooth", 1, {{"label_smoothing", 0.1}});
  r = run_cohex("pretrain --config " + shell_quote(smoothing.string()));
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("label_smoothing"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir_ / "smooth"));
}

// Data parallelism reaches pre-training through the one loop: two ranks (batch 4
// each) against one process (batch 4), at a learning rate of 1e-30 (it must be > 0), whose
// updates vanish in float32 rounding, so that the weights stay the fresh ones. The training corpus
// is one line repeated, so both ranks hold the same rows at every step: had they drawn their masks
// and replacements from one stream, each rank's loss would be the one process's and so would their
// mean. The validation (varied texts, its own file) is sharded over the ranks and must equal the
// one process's to the bit.
TEST_F(PretrainTest, TwoRanksMaskApartAndScoreValidationLikeOneProcess) {
  std::string same;
  for (int i = 0; i < 32; ++i) same += pairs_[0].hypothesis + "\n";
  write_file_atomic(dir_ / "same.txt", same);
  auto config = [&](const std::string& name) {
    const fs::path path =
        write_config(name, 1, {{"learning_rate", 1e-30}, {"eval_every", "epoch"}}, "rtd");
    Json doc = read_json_file(path.string());
    doc["model"]["dropout"] = 0.0;
    doc["corpus"] = {{"files", {(dir_ / "same.txt").string()}},
                     {"val_files", {(dir_ / "texts.txt").string()}}};
    write_file_atomic(path, doc.dump(2));
    return shell_quote(path.string());
  };
  auto one = run_cohex("--quiet pretrain --config " + config("one"));
  ASSERT_EQ(one.exit_code, 0) << one.output;
  auto two = run_cohex("launch --nproc 2 -- --quiet pretrain --config " + config("two"));
  ASSERT_EQ(two.exit_code, 0) << two.output;
  std::vector<Json> a_steps, b_steps, a_val, b_val;
  for (const Json& j : log_lines(dir_ / "one", true))
    (j.contains("eval") ? a_val : a_steps).push_back(j);
  for (const Json& j : log_lines(dir_ / "two", true))
    (j.contains("eval") ? b_val : b_steps).push_back(j);
  ASSERT_EQ(a_steps.size(), 8u);
  ASSERT_EQ(b_steps.size(), 4u);
  for (size_t i = 0; i < b_steps.size(); ++i) {
    EXPECT_NE(a_steps[i].at("loss").get<double>(), b_steps[i].at("loss").get<double>())
        << "step " << i + 1 << ": rank 1 masked like rank 0";
  }
  // texts.txt holds 2 lines per golden pair: several batches of 4, so both ranks score some.
  ASSERT_EQ(a_val.size(), 1u);
  ASSERT_EQ(b_val.size(), 1u);
  for (const char* key : {"loss", "mlm_loss", "mlm_accuracy", "rtd_loss", "rtd_accuracy",
                          "replaced_share", "masked_tokens"}) {
    EXPECT_EQ(a_val[0].at(key), b_val[0].at(key)) << key;
  }
}

}  // namespace
}  // namespace cohex::train
