// Config parsing: defaults, overrides, and every kind of bad input (unit level and through the
// CLI, which must exit with status 2 and name the key or the file).

#include "train/options.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <optional>
#include <set>

#include "core/file_util.h"
#include "core/pair_record.h"
#include "tests/testing.h"

namespace cohex::train {
namespace {
namespace fs = std::filesystem;
using testing::run_cohex;
using testing::shell_quote;

Json minimal_doc() {
  return Json::parse(R"({"model": {"init": "m"}, "data": {"train": "a.tsv", "val": "b.tsv"},
                         "output_dir": "out"})");
}

std::string error_of(const Json& doc) {
  return testing::user_error_of([&] { parse_train_config(doc, "c.json"); });
}

TEST(TrainConfig, DefaultsAreThePaperRecipe) {
  TrainConfig c = parse_train_config(minimal_doc(), "c.json");
  EXPECT_EQ(c.train.epochs, 3);
  EXPECT_EQ(c.train.batch_size, 8);
  EXPECT_DOUBLE_EQ(c.train.learning_rate, 5e-5);
  EXPECT_DOUBLE_EQ(c.train.weight_decay, 0.02);
  EXPECT_DOUBLE_EQ(c.train.label_smoothing, 0.05);
  EXPECT_EQ(c.train.warmup_steps, 0);
  EXPECT_EQ(c.train.scheduler, ScheduleKind::kLinear);
  EXPECT_DOUBLE_EQ(c.train.adam_beta1, 0.9);
  EXPECT_DOUBLE_EQ(c.train.adam_beta2, 0.999);
  EXPECT_DOUBLE_EQ(c.train.adam_epsilon, 1e-8);
  EXPECT_DOUBLE_EQ(c.train.max_grad_norm, 1.0);
  EXPECT_TRUE(c.train.shuffle);
  EXPECT_EQ(c.train.seed, 0);
  EXPECT_TRUE(c.train.eval_every.epoch);
  EXPECT_EQ(c.train.select_best, SelectBest::kValMacroF1);
  EXPECT_FALSE(c.train.bf16);  // fp32 unless asked (Hugging Face's bf16=False)
  EXPECT_FALSE(c.train.group_by_length);
  EXPECT_FALSE(c.model.dropout.has_value());
  EXPECT_TRUE(c.data.test.empty());
  EXPECT_EQ(c.output_dir, "out");
}

TEST(TrainConfig, ShippedPaperConfigParses) {
  Json doc = read_json_file((testing::source_dir() / "configs/train/paper.json").string());
  TrainConfig c = parse_train_config(doc, "paper.json");
  EXPECT_EQ(c.train.epochs, 3);
  EXPECT_DOUBLE_EQ(c.train.weight_decay, 0.02);
  EXPECT_DOUBLE_EQ(c.train.label_smoothing, 0.05);
  EXPECT_EQ(c.data.train, "coexp:preprocessed/train.csv");
}

TEST(TrainConfig, OverridesAndEvalEvery) {
  Json doc = minimal_doc();
  apply_override(&doc, "train.epochs=1");
  apply_override(&doc, "model.dropout=0.1");
  apply_override(&doc, "train.eval_every=50");
  apply_override(&doc, "train.bf16=true");
  TrainConfig c = parse_train_config(doc, "c.json");
  EXPECT_EQ(c.train.epochs, 1);
  EXPECT_TRUE(c.train.bf16);
  ASSERT_TRUE(c.model.dropout.has_value());
  EXPECT_DOUBLE_EQ(*c.model.dropout, 0.1);
  EXPECT_FALSE(c.train.eval_every.epoch);
  EXPECT_EQ(c.train.eval_every.steps, 50);
  // to_json spells every field out and parses back to the same config.
  TrainConfig again = parse_train_config(to_json(c), "c.json");
  EXPECT_EQ(to_json(again), to_json(c));
}

// run_info.json and the resume key of checkpoints hold this serialisation: its keys, their
// JSON types and the defaults' spellings must stay as they are, or --resume of an earlier run
// would see another config.
TEST(TrainConfig, SerialisesTheDefaultsAsRunInfoRecordsThem) {
  Json doc = minimal_doc();
  EXPECT_EQ(to_json(parse_train_config(doc, "c.json")).dump(),
            R"({"data":{"test":"","train":"a.tsv","val":"b.tsv"},)"
            R"("model":{"dropout":null,"init":"m","max_length":512,"tokenizer":""},)"
            R"("output_dir":"out",)"
            R"("train":{"adam_beta1":0.9,"adam_beta2":0.999,"adam_epsilon":1e-08,"batch_size":8,)"
            R"("bf16":false,"dist_timeout_s":1800.0,"epochs":3,"eval_every":"epoch",)"
            R"("group_by_length":false,"keep_checkpoints":1,"label_smoothing":0.05,)"
            R"("learning_rate":5e-05,"max_grad_norm":1.0,"scheduler":"linear","seed":0,)"
            R"("select_best":"val_macro_f1","shuffle":true,"threads":0,"warmup_steps":0,)"
            R"("weight_decay":0.02}})");
  doc["data"]["unseen_task_types"] = {"make salad"};
  doc["train"]["scheduler"] = "cosine";
  doc["train"]["select_best"] = "last";
  doc["train"]["eval_every"] = 7;
  const Json j = to_json(parse_train_config(doc, "c.json"));
  EXPECT_EQ(j["data"]["unseen_task_types"], Json({"make salad"}));
  EXPECT_EQ(j["train"]["scheduler"], "cosine");
  EXPECT_EQ(j["train"]["select_best"], "last");
  EXPECT_EQ(j["train"]["eval_every"], 7);
}

// The reference is made from the tables that parse and write the config: every key the
// serialiser writes is in it, with a type and a meaning, and nothing else is.
TEST(ConfigReference, ListsEveryKeyTheConfigWrites) {
  Json doc = minimal_doc();
  doc["data"]["unseen_task_types"] = {"make salad"};
  const Json written = to_json(parse_train_config(doc, "c.json"));
  const std::vector<ConfigSection> reference = train_config_reference();
  std::set<std::string> listed, expected;
  for (const ConfigSection& section : reference) {
    for (const ConfigKey& k : section.keys) {
      EXPECT_FALSE(k.type.empty()) << k.key;
      EXPECT_FALSE(k.comment.empty()) << k.key;
      listed.insert(section.name.empty() ? k.key : section.name + "." + k.key);
    }
  }
  for (auto it = written.begin(); it != written.end(); ++it) {
    if (!it.value().is_object()) {
      expected.insert(it.key());
      continue;
    }
    for (auto k = it.value().begin(); k != it.value().end(); ++k) {
      expected.insert(it.key() + "." + k.key());
    }
  }
  EXPECT_EQ(listed, expected);
  const std::string md = config_reference_markdown(reference);
  EXPECT_NE(md.find("| `epochs` | integer | `3` | passes over the training data |"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("| `scheduler` | one of linear, constant, constant_with_warmup, cosine | "
                    "`\"linear\"` |"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("| `init` | string | required |"), std::string::npos) << md;
}

TEST(TrainConfig, UnknownKeyListsTheValidOnes) {
  Json doc = minimal_doc();
  doc["train"]["learning_rat"] = 1e-4;
  std::string msg = error_of(doc);
  EXPECT_NE(msg.find("c.json: train"), std::string::npos) << msg;
  EXPECT_NE(msg.find("\"learning_rat\""), std::string::npos) << msg;
  EXPECT_NE(msg.find("learning_rate"), std::string::npos) << msg;
  EXPECT_NE(msg.find("label_smoothing"), std::string::npos) << msg;

  Json top = minimal_doc();
  top["outputdir"] = "x";
  EXPECT_NE(error_of(top).find("\"outputdir\""), std::string::npos);
}

TEST(TrainConfig, WrongTypesAndRanges) {
  auto with = [](const char* section, const char* key, Json value) {
    Json doc = minimal_doc();
    doc[section][key] = value;
    return error_of(doc);
  };
  EXPECT_NE(with("train", "epochs", "3").find("\"epochs\" has the wrong type"), std::string::npos);
  EXPECT_NE(with("train", "shuffle", 1).find("\"shuffle\""), std::string::npos);
  EXPECT_NE(with("train", "epochs", 0).find("\"epochs\" must be >= 1"), std::string::npos);
  EXPECT_NE(with("train", "scheduler", "cyclic").find("\"scheduler\" must be one of"),
            std::string::npos);
  EXPECT_NE(with("train", "label_smoothing", 1.5).find("\"label_smoothing\""), std::string::npos);
  EXPECT_NE(with("train", "eval_every", "sometimes").find("\"eval_every\""), std::string::npos);
  EXPECT_NE(with("train", "select_best", "val_f1").find("\"select_best\""), std::string::npos);
  EXPECT_NE(with("model", "dropout", 1.0).find("\"dropout\""), std::string::npos);
  Json no_init = minimal_doc();
  no_init["model"].erase("init");
  EXPECT_NE(error_of(no_init).find("missing required key \"init\""), std::string::npos);
}

TEST(TrainConfig, ResolvePathsNamesMissingFiles) {
  fs::path dir = testing::make_temp_dir("train-options");
  write_pairs_tsv((dir / "train.tsv").string(), {});
  TrainConfig c = parse_train_config(minimal_doc(), "c.json");
  c.model.init = dir.string();
  c.data.train = (dir / "train.tsv").string();
  c.data.val = (dir / "missing-val.tsv").string();
  try {
    resolve_paths(&c, "c.json");
    FAIL() << "expected a UserError";
  } catch (const UserError& e) {
    std::string msg = e.what();
    EXPECT_NE(msg.find("\"val\""), std::string::npos) << msg;
    EXPECT_NE(msg.find("missing-val.tsv"), std::string::npos) << msg;
  }
  fs::remove_all(dir);
}

// A model.max_length left unset follows the init's absolute positions (bert-tiny's config with
// 128 of them, as a folder and as an architecture file; RoBERTa's two padding rows; DeBERTa-v2
// with position_biased_input); relative positions (DeBERTa-v3) keep 512, and a value the
// config sets is kept as given (the trainer refuses one above the limit).
TEST(TrustAtTheSeams, MaxLengthFollowsTheModelsPositions) {
  const fs::path dir = testing::make_temp_dir("train-max-length");
  write_pairs_tsv((dir / "train.tsv").string(), {});
  write_pairs_tsv((dir / "val.tsv").string(), {});
  auto model_with = [&](const std::string& name, const std::string& fixture, const Json& changes) {
    Json config = read_json_file((testing::fixtures_dir() / fixture / "config.json").string());
    config.update(changes);
    write_file_atomic(dir / name / "config.json", config.dump(2));
    return dir / name;
  };
  auto resolved = [&](const fs::path& init, std::optional<int> max_length = std::nullopt) {
    Json doc = minimal_doc();
    doc["model"]["init"] = init.string();
    if (max_length) doc["model"]["max_length"] = *max_length;
    doc["data"] = {{"train", (dir / "train.tsv").string()}, {"val", (dir / "val.tsv").string()}};
    TrainConfig c = parse_train_config(doc, "c.json");
    resolve_paths(&c, "c.json");
    return c.model.max_length;
  };
  const fs::path bert = model_with("bert-128", "bert-tiny", {{"max_position_embeddings", 128}});
  EXPECT_EQ(resolved(bert), 128);
  EXPECT_EQ(resolved(bert / "config.json"), 128);  // an architecture file
  EXPECT_EQ(resolved(model_with("roberta-130", "roberta-tiny",
                                {{"max_position_embeddings", 130}, {"pad_token_id", 1}})),
            128);
  EXPECT_EQ(
      resolved(model_with("deberta-v2-128", "deberta-v3-tiny",
                          {{"max_position_embeddings", 128}, {"position_biased_input", true}})),
      128);
  EXPECT_EQ(resolved(testing::fixtures_dir() / "deberta-v3-tiny"), 512);  // relative only
  EXPECT_EQ(resolved(testing::fixtures_dir() / "bert-tiny"), 256);
  // Set in the config: kept, below or above the limit.
  EXPECT_EQ(resolved(bert, 64), 64);
  EXPECT_EQ(resolved(bert, 512), 512);
  EXPECT_EQ(resolved(bert, 0), 0);
}

// Through the CLI: exit status 2 and one line naming the key or the file.
class TrainCliErrors : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = testing::make_temp_dir("train-cli");
    write_pairs_tsv((dir_ / "train.tsv").string(),
                    {{"t-1", "boil water", "plan", "premise", "hypothesis", "E"}});
    doc_ = Json::parse(R"({"model": {}, "data": {}, "train": {"epochs": 1}})");
    doc_["model"]["init"] = (testing::fixtures_dir() / "deberta-v3-tiny").string();
    doc_["data"]["train"] = (dir_ / "train.tsv").string();
    doc_["data"]["val"] = (dir_ / "train.tsv").string();
    doc_["output_dir"] = (dir_ / "out").string();
  }
  void TearDown() override { fs::remove_all(dir_); }

  testing::CommandResult train_with(const Json& doc, const std::string& extra = "") {
    const fs::path config = dir_ / "config.json";
    write_file_atomic(config, doc.dump(2));
    return run_cohex("--quiet train --config " + shell_quote(config.string()) + extra);
  }

  fs::path dir_;
  Json doc_;
};

TEST_F(TrainCliErrors, UnknownKey) {
  Json doc = doc_;
  doc["train"]["epoch"] = 2;
  auto r = train_with(doc);
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("unknown key \"epoch\""), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("epochs"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir_ / "out"));
}

TEST_F(TrainCliErrors, WrongType) {
  auto r = train_with(doc_, " --set train.batch_size=eight");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  // The value came from --set, so the message names it rather than the config file.
  EXPECT_NE(r.output.find("--set train.batch_size=eight: key \"batch_size\" in train has the "
                          "wrong type (got string)"),
            std::string::npos)
      << r.output;
}

TEST_F(TrainCliErrors, MissingDataFile) {
  Json doc = doc_;
  doc["data"]["val"] = (dir_ / "nowhere" / "val.tsv").string();
  auto r = train_with(doc);
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("nowhere/val.tsv"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("\"val\""), std::string::npos) << r.output;
}

TEST_F(TrainCliErrors, MissingModelAndMalformedJson) {
  Json doc = doc_;
  doc["model"]["init"] = (dir_ / "no-model").string();
  auto r = train_with(doc);
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("no-model"), std::string::npos) << r.output;

  write_file_atomic(dir_ / "bad.json", "{\"model\": ");
  auto bad = run_cohex("train --config " + shell_quote((dir_ / "bad.json").string()));
  EXPECT_EQ(bad.exit_code, 2) << bad.output;
  EXPECT_NE(bad.output.find("bad.json"), std::string::npos) << bad.output;
}

TEST_F(TrainCliErrors, BadLabelInData) {
  write_pairs_tsv((dir_ / "bad.tsv").string(),
                  {{"t-1", "boil water", "plan", "premise", "hypothesis", "X"}});
  Json doc = doc_;
  doc["data"]["train"] = (dir_ / "bad.tsv").string();
  auto r = train_with(doc);
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("bad.tsv"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("\"label\""), std::string::npos) << r.output;
}

}  // namespace
}  // namespace cohex::train
