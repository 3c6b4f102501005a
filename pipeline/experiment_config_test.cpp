// Experiment configs: typed keys, unknown keys rejected with the file and key named,
// relative paths resolved against the file, and the rules between keys.

#include "pipeline/experiment_config.h"

#include <gtest/gtest.h>

#include <filesystem>

#include "core/error.h"
#include "core/file_util.h"
#include "tests/testing.h"

namespace cohex::pipeline {
namespace {
namespace fs = std::filesystem;

fs::path write_config(const std::string& text) {
  static int counter = 0;
  const fs::path dir = testing::make_temp_dir("expcfg");
  const fs::path path = dir / ("exp" + std::to_string(counter++) + ".json");
  write_file_atomic(path, text);
  return path;
}

std::string error_of(const std::string& text) {
  const fs::path path = write_config(text);
  return testing::user_error_of([&] { load_experiment_config(path.string()); });
}

TEST(ExperimentConfig, ReadsSystemsAndResolvesPathsAgainstTheFile) {
  const fs::path path = write_config(R"({
    "name": "x", "data": {"split_dir": "splits", "unseen_task_types": ["cook egg"]},
    "seeds": [3, 4],
    "generate": {"config": "gen.json", "count": 10},
    "vocabulary": {"size": 500},
    "systems": [
      {"name": "A", "model": "m", "mode": "zero-shot", "max_length": 128},
      {"name": "B", "architecture": "arch.json", "mode": "fine-tune", "recipe": "r.json",
       "train_data": {"exclude": "counterfactual", "add_generated": true, "fraction": 0.5}},
      {"name": "C", "model": "m", "mode": "fine-tune", "recipe": "r.json",
       "train_data": {"generate": {"config": "own.json", "count": 6200, "seed": 9,
                                   "allow_fewer": true}}}
    ]})");
  const fs::path dir = path.parent_path();
  ExperimentConfig c = load_experiment_config(path.string());
  EXPECT_EQ(c.name, "x");
  EXPECT_EQ(c.seeds, (std::vector<long long>{3, 4}));
  EXPECT_EQ(c.data.split_dir, (dir / "splits").string());
  EXPECT_EQ(c.generate.config, (dir / "gen.json").string());
  EXPECT_EQ(c.generate.count, 10);
  EXPECT_EQ(c.vocabulary.size, 500);
  ASSERT_EQ(c.systems.size(), 3u);
  EXPECT_EQ(c.data.unseen_task_types, std::vector<std::string>{"cook egg"});
  EXPECT_EQ(c.systems[2].train_data.generate.config, (dir / "own.json").string());
  EXPECT_EQ(c.systems[2].train_data.generate.count, 6200);
  EXPECT_EQ(c.systems[2].train_data.generate.seed, 9);
  EXPECT_TRUE(c.systems[2].train_data.generate.allow_fewer);
  EXPECT_FALSE(c.generate.allow_fewer);
  EXPECT_FALSE(c.systems[2].train_data.is_identity());
  EXPECT_EQ(c.systems[0].max_length, 128);
  EXPECT_EQ(c.systems[0].model, "m");  // relative to models_dir, not to the file
  EXPECT_EQ(c.systems[1].architecture, (dir / "arch.json").string());
  EXPECT_EQ(c.systems[1].recipe, (dir / "r.json").string());
  EXPECT_TRUE(c.systems[1].train_data.add_generated);
  EXPECT_EQ(c.systems[1].train_data.exclude, TrainExclusion::kCounterfactual);
  EXPECT_EQ(c.systems[0].train_data.exclude, TrainExclusion::kNone);
  EXPECT_DOUBLE_EQ(c.systems[1].train_data.fraction, 0.5);
  EXPECT_FALSE(c.systems[1].train_data.is_identity());
  EXPECT_TRUE(c.systems[0].train_data.is_identity());
  EXPECT_EQ(c.systems[0].mode, SystemMode::kZeroShot);
  EXPECT_EQ(c.systems[1].mode, SystemMode::kFineTune);
}

// Every mode a config may name reads back as the mode it spells, and is written out the same.
TEST(ExperimentConfig, ModesReadAndWriteWithOneSpelling) {
  for (const char* name : {"zero-shot", "fine-tune", "rules", "hybrid"}) {
    const std::optional<SystemMode> mode = parse_experiment_mode(name);
    ASSERT_TRUE(mode.has_value()) << name;
    EXPECT_STREQ(mode_name(*mode), name);
  }
  EXPECT_EQ(parse_experiment_mode("rules"), SystemMode::kRules);
  EXPECT_EQ(parse_experiment_mode("hybrid"), SystemMode::kHybrid);
  // The report's own rows are not an experiment's modes.
  EXPECT_STREQ(mode_name(SystemMode::kBaseline), "baseline");
  EXPECT_STREQ(mode_name(SystemMode::kPretrain), "pretrain");
  EXPECT_FALSE(parse_experiment_mode("baseline").has_value());
  EXPECT_FALSE(parse_experiment_mode("pretrain").has_value());
  EXPECT_FALSE(parse_experiment_mode("Zero-shot").has_value());
  EXPECT_EQ(experiment_modes_text(), "zero-shot, fine-tune, rules or hybrid");
}

// train_data.exclude reads and writes with one spelling too; "" keeps every pair.
TEST(ExperimentConfig, ExclusionsReadAndWriteWithOneSpelling) {
  for (const char* name : {"", "robofail", "counterfactual"}) {
    const std::optional<TrainExclusion> e = parse_train_exclusion(name);
    ASSERT_TRUE(e.has_value()) << name;
    EXPECT_STREQ(exclusion_name(*e), name);
  }
  EXPECT_EQ(parse_train_exclusion("robofail"), TrainExclusion::kRoboFail);
  EXPECT_FALSE(parse_train_exclusion("RoboFail").has_value());
  EXPECT_NE(error_of(R"({"name": "x", "data": {"split_dir": "s"},
                         "systems": [{"name": "A", "model": "m", "mode": "zero-shot",
                                      "train_data": {"exclude": "cf"}}]})")
                .find("systems[0]: train_data.exclude must be robofail or counterfactual, got "
                      "\"cf\""),
            std::string::npos);
  // A rules system takes no train_data, whatever it says.
  EXPECT_NE(error_of(R"({"name": "x", "data": {"split_dir": "s"},
                         "systems": [{"name": "R", "mode": "rules",
                                      "train_data": {"exclude": "cf"}}]})")
                .find("a rules system takes no"),
            std::string::npos);
}

TEST(ExperimentConfig, UnknownKeysAreErrorsNamingTheKey) {
  EXPECT_NE(error_of(R"({"name": "x", "data": {"split_dir": "s"}, "sedes": [0],
                         "systems": [{"name": "A", "model": "m", "mode": "zero-shot"}]})")
                .find("sedes"),
            std::string::npos);
  EXPECT_NE(error_of(R"({"name": "x", "data": {"split_dir": "s"},
                         "systems": [{"name": "A", "model": "m", "mode": "zero-shot",
                                      "max_len": 3}]})")
                .find("max_len"),
            std::string::npos);
  EXPECT_NE(error_of(R"({"name": "x", "data": {"split_dir": "s"}, "generate": {"cfg": "g"},
                         "systems": [{"name": "A", "model": "m", "mode": "zero-shot"}]})")
                .find("cfg"),
            std::string::npos);
  // The held-out task types are the split's, so they sit in `data`; the old place says where they
  // went.
  EXPECT_NE(error_of(R"({"name": "x", "data": {"split_dir": "s"}, "unseen_task_types": ["a"],
                         "systems": [{"name": "A", "model": "m", "mode": "zero-shot"}]})")
                .find("is now \"data.unseen_task_types\""),
            std::string::npos);
}

TEST(ExperimentConfig, RulesBetweenKeys) {
  // Exactly one of model and architecture.
  EXPECT_NE(error_of(R"({"name": "x", "data": {"split_dir": "s"},
                         "systems": [{"name": "A", "model": "m", "architecture": "a.json",
                                      "mode": "fine-tune", "recipe": "r.json"}]})")
                .find("exactly one"),
            std::string::npos);
  EXPECT_NE(error_of(R"({"name": "x", "data": {"split_dir": "s"},
                         "systems": [{"name": "A", "mode": "zero-shot"}]})")
                .find("exactly one"),
            std::string::npos);
  // A from-scratch model cannot be used zero-shot.
  EXPECT_NE(error_of(R"({"name": "x", "data": {"split_dir": "s"},
                         "systems": [{"name": "A", "architecture": "a.json",
                                      "mode": "zero-shot"}]})")
                .find("fine-tune"),
            std::string::npos);
  // add_generated needs a generate section.
  EXPECT_NE(error_of(R"({"name": "x", "data": {"split_dir": "s"},
                         "systems": [{"name": "A", "model": "m", "mode": "fine-tune",
                                      "recipe": "r.json",
                                      "train_data": {"add_generated": true}}]})")
                .find("generate"),
            std::string::npos);
  EXPECT_NE(error_of(R"({"name": "x", "data": {"split_dir": "s"},
                         "systems": [{"name": "A", "model": "m", "mode": "zero-shot",
                                      "max_length": -1}]})")
                .find("max_length"),
            std::string::npos);
  EXPECT_NE(error_of(R"({"name": "x", "data": {"split_dir": "s"}, "vocabulary": {"size": 2},
                         "systems": [{"name": "A", "model": "m", "mode": "zero-shot"}]})")
                .find("vocabulary.size"),
            std::string::npos);
  // A system's own generated data needs a generator config; unknown keys in it are refused.
  EXPECT_NE(error_of(R"({"name": "x", "data": {"split_dir": "s"},
                         "systems": [{"name": "A", "model": "m", "mode": "fine-tune",
                                      "recipe": "r.json",
                                      "train_data": {"generate": {"count": 10}}}]})")
                .find("train_data.generate: seed and count need a \"config\""),
            std::string::npos);
  EXPECT_NE(error_of(R"({"name": "x", "data": {"split_dir": "s"},
                         "systems": [{"name": "A", "model": "m", "mode": "fine-tune",
                                      "recipe": "r.json",
                                      "train_data": {"generate": {"config": "g.json",
                                                                  "size": 10}}}]})")
                .find("unknown key \"size\""),
            std::string::npos);
  // A rules system takes no model or training.
  EXPECT_NE(error_of(R"({"name": "x", "data": {"split_dir": "s"},
                         "systems": [{"name": "R", "mode": "rules", "model": "m"}]})")
                .find("a rules system takes no"),
            std::string::npos);
  EXPECT_NE(error_of(R"({"name": "x", "data": {"split_dir": "s"},
                         "systems": [{"name": "R", "mode": "guess"}]})")
                .find(": systems[0]: key \"mode\" must be zero-shot, fine-tune, rules or hybrid, "
                      "got \"guess\""),
            std::string::npos);
  EXPECT_NE(error_of(R"({"name": "x", "data": {"split_dir": "s"},
                         "systems": [{"name": "B", "mode": "baseline"}]})")
                .find("key \"mode\" must be zero-shot, fine-tune, rules or hybrid, got "
                      "\"baseline\""),
            std::string::npos);
  // A hybrid system names an earlier model system as its fallback, and trains nothing itself.
  EXPECT_NE(error_of(R"({"name": "x", "data": {"split_dir": "s"},
                         "systems": [{"name": "H", "mode": "hybrid"}]})")
                .find("needs \"fallback\""),
            std::string::npos);
  EXPECT_NE(error_of(R"({"name": "x", "data": {"split_dir": "s"},
                         "systems": [{"name": "H", "mode": "hybrid", "fallback": "A"},
                                     {"name": "A", "model": "m", "mode": "zero-shot"}]})")
                .find("listed before"),
            std::string::npos);
  EXPECT_NE(error_of(R"({"name": "x", "data": {"split_dir": "s"},
                         "systems": [{"name": "R", "mode": "rules"},
                                     {"name": "H", "mode": "hybrid", "fallback": "R"}]})")
                .find("not the name of a zero-shot or fine-tune system"),
            std::string::npos);
  EXPECT_NE(error_of(R"({"name": "x", "data": {"split_dir": "s"},
                         "systems": [{"name": "A", "model": "m", "mode": "zero-shot"},
                                     {"name": "H", "mode": "hybrid", "fallback": "A",
                                      "recipe": "r.json"}]})")
                .find("a hybrid system takes no"),
            std::string::npos);
  EXPECT_NE(error_of(R"({"name": "x", "data": {"split_dir": "s"},
                         "systems": [{"name": "A", "model": "m", "mode": "zero-shot",
                                      "fallback": "B"}]})")
                .find("for mode hybrid only"),
            std::string::npos);
  // "free_text" (the checker's free-text reader) is for the rule checker's rows only.
  EXPECT_NE(error_of(R"({"name": "x", "data": {"split_dir": "s"},
                         "systems": [{"name": "A", "model": "m", "mode": "zero-shot",
                                      "free_text": true}]})")
                .find("\"free_text\" is for modes rules and hybrid only"),
            std::string::npos);
  // A wrong type names the key.
  EXPECT_NE(error_of(R"({"name": "x", "data": {"split_dir": "s"}, "seeds": "0",
                         "systems": [{"name": "A", "model": "m", "mode": "zero-shot"}]})")
                .find("seeds"),
            std::string::npos);
}

}  // namespace
}  // namespace cohex::pipeline
