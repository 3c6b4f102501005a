// The golden test of the trainer: replays the `training` section of
// fixtures_dir()/deberta-v3-tiny.golden.json (made with Hugging Face Transformers 4.27 / PyTorch:
// AdamW as the Trainer's adamw_hf, linear schedule, clipping, LabelSmoother) and matches every
// step's loss, lr and grad_norm, and the logits of the trained model on cases 0-3.

#include <gtest/gtest.h>

#include <sstream>

#include "model/batching.h"
#include "train/model_init.h"
#include "train/options.h"
#include "train/test_fixtures.h"
#include "train/trainer.h"

namespace cohex::train {
namespace {
namespace fs = std::filesystem;

TEST(TrainerGolden, ReplaysTheReferenceTrajectory) {
  const Json golden = test::golden_deberta();
  const Json& tr = golden.at("training");
  const double atol = tr.at("atol").get<double>();
  ASSERT_FALSE(tr.at("shuffle").get<bool>());
  ASSERT_EQ(tr.at("schedule").get<std::string>(), "linear");

  const fs::path dir = testing::make_temp_dir("trainer-golden");
  write_pairs_tsv((dir / "train.tsv").string(), test::golden_training_pairs(golden));

  Json doc = test::tiny_config(dir / "train.tsv", dir / "train.tsv", dir / "out");
  Json& t = doc["train"];
  t["epochs"] = 1;
  t["batch_size"] = tr.at("batch_size");
  t["learning_rate"] = tr.at("learning_rate");
  t["weight_decay"] = tr.at("weight_decay");
  t["label_smoothing"] = tr.at("label_smoothing");
  t["adam_beta1"] = tr.at("adam_betas").at(0);
  t["adam_beta2"] = tr.at("adam_betas").at(1);
  t["adam_epsilon"] = tr.at("adam_eps");
  t["max_grad_norm"] = tr.at("max_grad_norm");
  t["warmup_steps"] = tr.at("warmup_steps");
  t["scheduler"] = "linear";
  t["shuffle"] = false;
  TrainConfig config = parse_train_config(doc, "golden");
  resolve_paths(&config, "golden");
  run_training(config, RunOptions{});

  // Every optimiser step of train_log.jsonl against the trajectory.
  std::vector<Json> steps;
  std::istringstream log(read_file(dir / "out" / "train_log.jsonl"));
  for (std::string line; std::getline(log, line);) {
    Json j = Json::parse(line);
    if (!j.contains("eval")) steps.push_back(j);
  }
  const Json& trajectory = tr.at("trajectory");
  ASSERT_EQ(steps.size(), trajectory.size());
  for (size_t i = 0; i < steps.size(); ++i) {
    const Json& want = trajectory[i];
    SCOPED_TRACE("step " + std::to_string(i + 1));
    EXPECT_EQ(steps[i].at("step").get<int>(), want.at("step").get<int>());
    EXPECT_NEAR(steps[i].at("lr").get<double>(), want.at("lr").get<double>(), atol);
    EXPECT_NEAR(steps[i].at("loss").get<double>(), want.at("loss").get<double>(), atol);
    EXPECT_NEAR(steps[i].at("grad_norm").get<double>(), want.at("grad_norm").get<double>(), atol);
  }

  // The trained model (final/) on cases 0-3, one at a time, from the fixture's own ids. The
  // fixture's id2label is entailment/neutral/contradiction, which is also our head's order.
  InitializedModel trained = load_model_folder(dir / "out" / "final");
  ASSERT_EQ(trained.model->config().id2label,
            (std::vector<std::string>{"entailment", "neutral", "contradiction"}));
  trained.model->eval();
  torch::NoGradGuard no_grad;
  const Json& want_logits = tr.at("logits_after_on_cases_0_3");
  for (size_t c = 0; c < want_logits.size(); ++c) {
    const Json& kase = golden.at("cases").at(c);
    model::Encoding e;
    e.input_ids = kase.at("input_ids").get<std::vector<long long>>();
    e.token_type_ids = kase.at("token_type_ids").get<std::vector<long long>>();
    e.tokens.assign(e.input_ids.size(), "");
    model::Batch b =
        model::collate({&e}, trained.tokenizer->pad_id(), trained.model->uses_token_type_ids());
    torch::Tensor logits = trained.model->forward(b)[0];
    for (int k = 0; k < 3; ++k) {
      EXPECT_NEAR(logits[k].item<double>(), want_logits[c][k].get<double>(), atol)
          << "case " << c << " logit " << k;
    }
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace cohex::train
