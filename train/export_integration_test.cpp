// `cohex export`: the exported folder is a Hugging Face folder (architectures, model_type,
// id2label/label2id, safetensors, tokenizer files) and reloads with identical logits.

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "core/run_info.h"
#include "model/batching.h"
#include "train/export.h"
#include "train/model_init.h"
#include "train/options.h"
#include "train/test_fixtures.h"
#include "train/trainer.h"

namespace cohex::train {
namespace {
namespace fs = std::filesystem;
using testing::run_cohex;
using testing::shell_quote;

torch::Tensor logits_on_golden_cases(const fs::path& dir) {
  InitializedModel m = load_model_folder(dir);
  m.model->eval();
  torch::NoGradGuard no_grad;
  const Json golden = test::golden_deberta();
  std::vector<model::Encoding> encodings;
  for (size_t i = 0; i < 6; ++i) {
    const Json& c = golden.at("cases").at(i);
    encodings.push_back(m.tokenizer->encode_pair(c.at("premise").get<std::string>(),
                                                 c.at("hypothesis").get<std::string>(), 512));
  }
  std::vector<const model::Encoding*> ptrs;
  for (const auto& e : encodings) ptrs.push_back(&e);
  return m.model->forward(
      model::collate(ptrs, m.tokenizer->pad_id(), m.model->uses_token_type_ids()));
}

class ExportTest : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = testing::make_temp_dir("train-export"); }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST_F(ExportTest, TrainedCheckpointExportsToAHuggingFaceFolderWithIdenticalLogits) {
  const Json golden = test::golden_deberta();
  write_pairs_tsv((dir_ / "train.tsv").string(), test::golden_training_pairs(golden));
  Json doc = test::tiny_config(dir_ / "train.tsv", dir_ / "train.tsv", dir_ / "run");
  doc["train"] = {{"epochs", 1}, {"batch_size", 8}, {"learning_rate", 1e-3}, {"threads", 1}};
  TrainConfig config = parse_train_config(doc, "export-test");
  resolve_paths(&config, "export-test");
  run_training(config, RunOptions{});
  const fs::path checkpoint = dir_ / "run" / "checkpoint-3";
  ASSERT_TRUE(fs::exists(checkpoint / "optimizer.safetensors"));

  auto r = run_cohex("export --checkpoint " + shell_quote(checkpoint.string()) + " --out " +
                     shell_quote((dir_ / "export").string()));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const fs::path out = dir_ / "export";
  Json cfg = read_json_file((out / "config.json").string());
  EXPECT_EQ(cfg.at("architectures"), Json::array({"DebertaV2ForSequenceClassification"}));
  EXPECT_EQ(cfg.at("model_type"), "deberta-v2");
  EXPECT_EQ(cfg.at("id2label").at("0"), "entailment");
  EXPECT_EQ(cfg.at("label2id").at("contradiction"), 2);
  for (const char* key :
       {"hidden_size", "num_hidden_layers", "num_attention_heads", "intermediate_size",
        "vocab_size", "relative_attention", "position_buckets", "pos_att_type",
        "max_position_embeddings", "layer_norm_eps", "pooler_hidden_size"}) {
    EXPECT_TRUE(cfg.contains(key)) << key;
  }
  EXPECT_TRUE(fs::exists(out / "model.safetensors"));
  EXPECT_TRUE(fs::exists(out / "spm.model"));
  EXPECT_FALSE(fs::exists(out / "optimizer.safetensors"));

  torch::Tensor before = logits_on_golden_cases(checkpoint);
  torch::Tensor after = logits_on_golden_cases(out);
  EXPECT_TRUE(torch::equal(before, after));

  // `cohex predict` on the export prints the same logits as on the checkpoint.
  auto predict = [&](const fs::path& model_dir, const char* name) {
    const fs::path file = dir_ / name;
    auto p = run_cohex("--quiet predict --model " + shell_quote(model_dir.string()) + " --data " +
                       shell_quote((dir_ / "train.tsv").string()) + " --out " +
                       shell_quote(file.string()));
    EXPECT_EQ(p.exit_code, 0) << p.output;
    return test::bytes_of(file);
  };
  const std::string from_checkpoint = predict(checkpoint, "checkpoint.jsonl");
  EXPECT_NE(from_checkpoint.find("\"logits\""), std::string::npos);
  EXPECT_EQ(from_checkpoint, predict(out, "export.jsonl"));
  // The trained weights differ from the initial ones (the export is not of the fixture).
  EXPECT_FALSE(
      torch::equal(before, logits_on_golden_cases(testing::fixtures_dir() / "deberta-v3-tiny")));

  // A run folder exports its best/.
  auto from_run = export_model(dir_ / "run", dir_ / "export-best");
  EXPECT_EQ(from_run.source, dir_ / "run" / "best");
  EXPECT_TRUE(torch::equal(logits_on_golden_cases(dir_ / "run" / "best"),
                           logits_on_golden_cases(dir_ / "export-best")));
}

TEST_F(ExportTest, HuggingFaceFolderWithoutArchitecturesGetsThem) {
  // The fixture's config.json has no "architectures": the export adds it.
  const fs::path out = dir_ / "fixture-export";
  export_model(testing::fixtures_dir() / "deberta-v3-tiny", out);
  Json cfg = read_json_file((out / "config.json").string());
  EXPECT_EQ(cfg.at("architectures")[0], "DebertaV2ForSequenceClassification");
  EXPECT_TRUE(torch::equal(logits_on_golden_cases(testing::fixtures_dir() / "deberta-v3-tiny"),
                           logits_on_golden_cases(out)));
}

TEST_F(ExportTest, BadInputsExitWithStatus2) {
  auto missing = run_cohex("export --checkpoint " + shell_quote((dir_ / "nothing").string()) +
                           " --out " + shell_quote((dir_ / "o").string()));
  EXPECT_EQ(missing.exit_code, 2) << missing.output;
  EXPECT_NE(missing.output.find("nothing"), std::string::npos) << missing.output;
  // An --out folder holding something else is never replaced.
  fs::create_directories(dir_ / "precious");
  write_file_atomic(dir_ / "precious" / "notes.txt", "keep me");
  auto refused = run_cohex("export --checkpoint " +
                           shell_quote((testing::fixtures_dir() / "deberta-v3-tiny").string()) +
                           " --out " + shell_quote((dir_ / "precious").string()));
  EXPECT_EQ(refused.exit_code, 2) << refused.output;
  EXPECT_TRUE(fs::exists(dir_ / "precious" / "notes.txt"));
}

// An export carries a model card (README.md) naming the base model, the data, the recipe and
// the scores of the run it came from, the cohex version and commit and the paper's BibTeX,
// and config.json says which Transformers format it is (the fixtures', 4.27).
TEST(TrustAtTheSeams, ExportWritesAModelCard) {
  const fs::path dir = testing::make_temp_dir("train-export-card");
  const Json golden = test::golden_deberta();
  write_pairs_tsv((dir / "train.tsv").string(), test::golden_training_pairs(golden));
  Json doc = test::tiny_config(dir / "train.tsv", dir / "train.tsv", dir / "run");
  doc["data"]["test"] = (dir / "train.tsv").string();
  doc["train"] = {{"epochs", 1}, {"batch_size", 8}, {"learning_rate", 7e-4}, {"threads", 1}};
  TrainConfig config = parse_train_config(doc, "export-card");
  resolve_paths(&config, "export-card");
  run_training(config, RunOptions{});

  auto r = run_cohex("export --checkpoint " + shell_quote((dir / "run").string()) + " --out " +
                     shell_quote((dir / "export").string()));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string card = read_file(dir / "export" / "README.md");
  const Json metrics = read_json_file((dir / "run" / "metrics.json").string());
  const std::string best_val =
      fmt::format("{:.4f}", metrics.at("best").at("val").at("macro_f1").get<double>());
  const std::string best_test =
      fmt::format("{:.4f}", metrics.at("best").at("test").at("macro_f1").get<double>());
  for (const std::string& part :
       {std::string("library_name: transformers"), std::string("## Base model"),
        (testing::fixtures_dir() / "deberta-v3-tiny").string(), std::string("## Training data"),
        (dir / "train.tsv").string(), std::string("## Training recipe"),
        std::string("train/learning_rate: 0.0007"), std::string("train/epochs: 1"),
        std::string("## Results"), best_val, best_test,
        fmt::format("cohex {} (commit {})", version(), git_commit()), std::string("@inproceedings"),
        std::string("Multimodal Coherent Explanation Generation of Robot Failures"),
        std::string("Pramanick, Pradip and Rossi, Silvia"), std::string("(IROS)"),
        std::string("2024")}) {
    EXPECT_NE(card.find(part), std::string::npos) << part << "\n" << card;
  }
  const Json fixture =
      read_json_file((testing::fixtures_dir() / "deberta-v3-tiny" / "config.json").string());
  const Json exported = read_json_file((dir / "export" / "config.json").string());
  EXPECT_EQ(exported.at("transformers_version"), fixture.at("transformers_version"));
  EXPECT_EQ(exported.at("transformers_version").get<std::string>().rfind("4.27.", 0), 0u);

  // A folder with no training run beside it still gets a card: what is known, and the citation.
  const fs::path bare = dir / "fixture-export";
  export_model(testing::fixtures_dir() / "deberta-v3-tiny", bare);
  const std::string bare_card = read_file(bare / "README.md");
  EXPECT_NE(bare_card.find("No cohex training run"), std::string::npos) << bare_card;
  EXPECT_NE(bare_card.find("@inproceedings"), std::string::npos) << bare_card;
  EXPECT_EQ(bare_card.find("## Results"), std::string::npos) << bare_card;
}

}  // namespace
}  // namespace cohex::train
