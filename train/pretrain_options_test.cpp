// The pre-training config: pre-training defaults, typed sections shared with
// `cohex train`, and settings that mean nothing in pre-training refused by name.

#include "train/pretrain_options.h"

#include <gtest/gtest.h>

#include "tests/testing.h"

namespace cohex::train {
namespace {

Json minimal() {
  return Json::parse(R"({"model": {"init": "arch.json"}, "corpus": {"files": ["a.txt"]},
                         "output_dir": "out"})");
}

TEST(PretrainConfig, DefaultsArePreTrainingOnes) {
  PretrainConfig c = parse_pretrain_config(minimal(), "p.json");
  EXPECT_EQ(c.model.max_length, 128);
  EXPECT_EQ(c.train.batch_size, 32);
  EXPECT_DOUBLE_EQ(c.train.learning_rate, 5e-4);
  EXPECT_EQ(c.train.select_best, SelectBest::kValLoss);
  EXPECT_DOUBLE_EQ(c.train.label_smoothing, 0.0);
  EXPECT_EQ(c.objective.type, PretrainObjectiveType::kMlm);
  EXPECT_DOUBLE_EQ(c.objective.masking.probability, 0.15);
  EXPECT_EQ(c.corpus.exclude_task_types,
            (std::vector<std::string>{"make salad", "warm water", "store egg"}));
  Json j = to_json(c);
  EXPECT_EQ(j["objective"]["whole_word"], false);
  EXPECT_EQ(j["train"]["epochs"], 1);
}

TEST(PretrainConfig, ErrorsNameTheSectionAndKey) {
  auto error_with = [](const std::string& path, const Json& value) {
    Json doc = minimal();
    doc[Json::json_pointer(path)] = value;
    return testing::user_error_of([&] { parse_pretrain_config(doc, "p.json"); });
  };
  EXPECT_NE(error_with("/train/label_smoothing", 0.1).find("label_smoothing"), std::string::npos);
  EXPECT_NE(error_with("/train/select_best", "val_macro_f1").find("select_best"),
            std::string::npos);
  EXPECT_NE(error_with("/objective/type", "rtd2").find("objective: key \"type\""),
            std::string::npos);
  EXPECT_NE(error_with("/objective/mask_probability", 0.0).find("mask_probability"),
            std::string::npos);
  EXPECT_NE(error_with("/corpus/shuffle", true).find("corpus"), std::string::npos);
  EXPECT_NE(error_with("/corpus/files", Json::array()).find("files"), std::string::npos);
  EXPECT_NE(error_with("/model/max_length", 0).find("max_length"), std::string::npos);
  EXPECT_NE(error_with("/train/epochs", 0).find("epochs"), std::string::npos);
  EXPECT_EQ(error_with("/train/epochs", 2), "");
}

// The pre-training reference shows pre-training's own defaults, and rtd's keys as rtd-only.
TEST(PretrainConfig, ReferenceShowsPreTrainingDefaults) {
  const std::string md = config_reference_markdown(pretrain_config_reference());
  EXPECT_NE(md.find("| `batch_size` | integer | `32` |"), std::string::npos) << md;
  EXPECT_NE(md.find("| `max_length` | integer | `128` |"), std::string::npos) << md;
  EXPECT_NE(md.find("| `type` | one of mlm, rtd | `\"mlm\"` |"), std::string::npos) << md;
  EXPECT_NE(md.find("| `rtd_weight` | number | unset | rtd only"), std::string::npos) << md;
  EXPECT_NE(md.find("| `files` | array of strings | required |"), std::string::npos) << md;
}

}  // namespace
}  // namespace cohex::train
