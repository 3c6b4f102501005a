// `cohex recipe` end to end on tiny sizes: every stage runs and is timed; a second
// run skips every stage (keeping their timings) and reports the same results; a stage whose output
// was removed runs again, continuing from its newest checkpoint.

#include <gtest/gtest.h>

#include "core/file_util.h"
#include "core/job_pool.h"
#include "core/json_fields.h"
#include "core/pair_record.h"
#include "data/pairs.h"
#include "tests/testing.h"
#include "train/test_fixtures.h"

namespace cohex::pipeline {
namespace {
namespace fs = std::filesystem;
using testing::run_cohex;
using testing::shell_quote;

class RecipeTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = testing::make_temp_dir("recipe");
    auto pairs = train::test::golden_training_pairs(train::test::golden_deberta());
    fs::create_directories(dir_ / "split");
    write_pairs_tsv((dir_ / "split/train.csv").string(), pairs);
    write_pairs_tsv((dir_ / "split/val.csv").string(),
                    std::vector<PairRecord>(pairs.begin(), pairs.begin() + 6));
    write_pairs_tsv((dir_ / "split/test.csv").string(),
                    std::vector<PairRecord>(pairs.begin() + 6, pairs.end()));
    Json arch = read_json_file((testing::fixtures_dir() / "deberta-v3-tiny/config.json").string());
    arch.erase("id2label");
    arch.erase("label2id");
    write_file_atomic(dir_ / "arch.json", arch.dump(2));
    const Json train = {{"epochs", 1}, {"batch_size", 8}, {"learning_rate", 1e-3}, {"threads", 1}};
    Json pretrain = {{"model", {{"init", "unused"}, {"max_length", 64}}},
                     {"corpus", {{"files", Json::array()}, {"val_fraction", 0.1}}},
                     {"train", train},
                     {"output_dir", "unused"}};
    pretrain["corpus"]["files"] = Json::array({(dir_ / "split/train.csv").string()});
    write_file_atomic(dir_ / "pretrain.json", pretrain.dump(2));
    Json ft = {{"model", {{"init", "unused"}}},
               {"data",
                {{"train", (dir_ / "split/train.csv").string()},
                 {"val", (dir_ / "split/val.csv").string()}}},
               {"train", train},
               {"output_dir", "unused"}};
    write_file_atomic(dir_ / "train.json", ft.dump(2));
    Json recipe = {{"name", "tiny"},
                   {"split_dir", (dir_ / "split").string()},
                   {"generate",
                    {{"config", (testing::source_dir() / "configs/datagen/paper-cf.json").string()},
                     {"count", 20},
                     {"seed", 3}}},
                   {"vocab_size", 300},
                   {"architecture", "arch.json"},
                   {"pretrain", "pretrain.json"},
                   {"coherence", "train.json"},
                   {"finetune", "train.json"},
                   {"max_length", 64},
                   {"seeds", {0}},
                   {"bootstrap_samples", 0},
                   {"hybrid_row", true},
                   {"hybrid_free_text", true}};
    write_file_atomic(dir_ / "recipe.json", recipe.dump(2));
  }
  void TearDown() override { fs::remove_all(dir_); }

  testing::CommandResult run_recipe() {
    return run_cohex("recipe " + shell_quote((dir_ / "recipe.json").string()) + " --out " +
                     shell_quote((dir_ / "out").string()));
  }

  fs::path dir_;
};

TEST_F(RecipeTest, RunsEveryStageThenSkipsThemAndResumesARemovedOne) {
  auto first = run_recipe();
  ASSERT_EQ(first.exit_code, 0) << first.output;
  const fs::path out = dir_ / "out";
  const Json timings = read_json_file((out / "timings.json").string());
  for (const char* stage : {"data", "vocab", "pretrain", "coherence", "finetune+eval"}) {
    ASSERT_TRUE(timings.contains(stage)) << timings.dump();
    EXPECT_GT(timings.at(stage).get<double>(), 0.0) << stage;
  }
  const std::string results = read_file(out / "finetune/results.md");
  EXPECT_NE(results.find("Offline recipe"), std::string::npos);
  // The hybrid row scores the recipe's own runs with the rule checker first: no second training.
  EXPECT_NE(results.find("| Offline recipe + rules | cohex (rules, else 1 run) |"),
            std::string::npos)
      << results;
  EXPECT_FALSE(fs::exists(out / "finetune/runs/offline-recipe-rules/seed-0/train"));
  EXPECT_NE(results.find("| Offline recipe + rules (free text) | cohex (rules, else 1 run) |"),
            std::string::npos)
      << results;
  const std::string hybrid_predictions =
      read_file(out / "finetune/runs/offline-recipe-rules/seed-0/eval/predictions.jsonl");
  EXPECT_NE(hybrid_predictions.find("\"fallback_label\""), std::string::npos);
  EXPECT_NE(first.output.find("Table I"), std::string::npos) << first.output;
  EXPECT_NE(first.output.find("recipe: finetune+eval (1 seed(s))"), std::string::npos)
      << first.output;
  const std::string encoder = read_file(out / "pretrain/final/model.safetensors");

  auto second = run_recipe();
  ASSERT_EQ(second.exit_code, 0) << second.output;
  for (const char* stage : {"data", "vocab", "pretrain", "coherence"}) {
    EXPECT_NE(second.output.find(std::string("recipe: ") + stage + " done"), std::string::npos)
        << second.output;
  }
  // Skipped stages keep the time measured when they ran.
  EXPECT_EQ(read_json_file((out / "timings.json").string()).at("pretrain"), timings.at("pretrain"));
  EXPECT_EQ(read_file(out / "finetune/results.md"), results);

  // A pre-training stopped after its last checkpoint: rerun continues from it, same weights.
  fs::remove(out / "pretrain/metrics.json");
  fs::remove_all(out / "pretrain/final");
  auto third = run_recipe();
  ASSERT_EQ(third.exit_code, 0) << third.output;
  EXPECT_NE(third.output.find("resuming from"), std::string::npos) << third.output;
  EXPECT_EQ(read_file(out / "pretrain/final/model.safetensors"), encoder);

  // "jobs": a second seed trains as a `cohex train` job; the finished first is reused.
  Json recipe = read_json_file((dir_ / "recipe.json").string());
  recipe["jobs"] = 2;
  write_file_atomic(dir_ / "recipe.json", recipe.dump(2));
  auto more = run_cohex("recipe " + shell_quote((dir_ / "recipe.json").string()) + " --out " +
                        shell_quote(out.string()) + " --seeds 0,1");
  ASSERT_EQ(more.exit_code, 0) << more.output;
  EXPECT_NE(more.output.find("recipe: finetune+eval (2 seed(s), 2 at once)"), std::string::npos)
      << more.output;
  EXPECT_NE(more.output.find("experiment: 1 training(s), 1 at once"), std::string::npos)
      << more.output;
  EXPECT_NE(read_file(out / "finetune/runs/offline-recipe/seed-1/train.log").find("val macro-F1"),
            std::string::npos);
  EXPECT_NE(read_file(out / "finetune/results.md").find("cohex (2 seeds)"), std::string::npos);
}

TEST_F(RecipeTest, ConfigErrorsNameTheKey) {
  Json recipe = read_json_file((dir_ / "recipe.json").string());
  recipe.erase("pretrain");
  recipe.erase("coherence");
  write_file_atomic(dir_ / "recipe.json", recipe.dump(2));
  auto r = run_recipe();
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("\"pretrain\", \"coherence\""), std::string::npos) << r.output;
  recipe["pretrain"] = "missing.json";
  write_file_atomic(dir_ / "recipe.json", recipe.dump(2));
  r = run_recipe();
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("missing.json"), std::string::npos) << r.output;
  recipe["pretrain"] = "pretrain.json";
  recipe["jobs"] = 0;
  write_file_atomic(dir_ / "recipe.json", recipe.dump(2));
  r = run_recipe();
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("key \"jobs\" must be at least 1"), std::string::npos) << r.output;
  // More than a second Ctrl-C can reach (core/interrupt.h).
  recipe["jobs"] = kMaxParallelJobs + 1;
  write_file_atomic(dir_ / "recipe.json", recipe.dump(2));
  r = run_recipe();
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("at most 64"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir_ / "out"));
  recipe["jobs"] = 1;
  recipe["nli_corpora"] = {"no-such-corpus.jsonl"};
  write_file_atomic(dir_ / "recipe.json", recipe.dump(2));
  r = run_recipe();
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("nli_corpora: file not found: "), std::string::npos) << r.output;
  recipe.erase("nli_corpora");
  recipe["nli_max_pairs"] = -1;
  write_file_atomic(dir_ / "recipe.json", recipe.dump(2));
  r = run_recipe();
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("key \"nli_max_pairs\" must be at least 0"), std::string::npos)
      << r.output;
  recipe.erase("nli_max_pairs");
  EXPECT_FALSE(fs::exists(dir_ / "out"));

  // --until: a stage name the recipe has, not with --init.
  recipe["jobs"] = 1;
  recipe.erase("coherence");
  write_file_atomic(dir_ / "recipe.json", recipe.dump(2));
  const std::string base = "recipe " + shell_quote((dir_ / "recipe.json").string()) + " --out " +
                           shell_quote((dir_ / "out").string());
  r = run_cohex(base + " --until finetune");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("expected data, vocab, pretrain or coherence"), std::string::npos)
      << r.output;
  r = run_cohex(base + " --until coherence");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("has no \"coherence\" stage"), std::string::npos) << r.output;
  r = run_cohex(base + " --until vocab --init " + shell_quote(dir_.string()));
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_FALSE(fs::exists(dir_ / "out"));
}

// --until: the stages up to the named one run, nothing after; the test split is never read
// (no fine-tuning, no evaluation), and --dry-run says so.
TEST_F(RecipeTest, UntilStopsBeforeTheFineTuning) {
  const std::string base = "recipe " + shell_quote((dir_ / "recipe.json").string()) + " --out " +
                           shell_quote((dir_ / "out").string()) + " --until vocab";
  auto plan = run_cohex(base + " --dry-run");
  ASSERT_EQ(plan.exit_code, 0) << plan.output;
  EXPECT_NE(plan.output.find("stops after vocab"), std::string::npos) << plan.output;
  EXPECT_EQ(plan.output.find("finetune+eval"), std::string::npos) << plan.output;
  EXPECT_EQ(plan.output.find("pretrain.json"), std::string::npos) << plan.output;
  auto r = run_cohex(base);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("recipe: stopped after vocab"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("Table I"), std::string::npos) << r.output;
  const fs::path out = dir_ / "out";
  EXPECT_TRUE(fs::exists(out / "finetune/data/generated.json"));
  EXPECT_TRUE(fs::exists(out / "vocab/config.json"));
  EXPECT_FALSE(fs::exists(out / "pretrain"));
  EXPECT_FALSE(fs::exists(out / "coherence"));
  EXPECT_FALSE(fs::exists(out / "finetune/runs"));
  EXPECT_FALSE(fs::exists(out / "finetune/results.md"));
  // Run again to a later stage: it goes on from there, the finished stages skipped.
  auto on = run_cohex("recipe " + shell_quote((dir_ / "recipe.json").string()) + " --out " +
                      shell_quote(out.string()) + " --until pretrain");
  ASSERT_EQ(on.exit_code, 0) << on.output;
  EXPECT_NE(on.output.find("recipe: vocab done"), std::string::npos) << on.output;
  EXPECT_TRUE(fs::exists(out / "pretrain/final/config.json"));
  EXPECT_FALSE(fs::exists(out / "finetune/runs"));
}

// An NLI corpus in MNLI's layout (made-up sentences; one line without a gold label): its texts
// join the vocabulary's and pre-training's corpus, its pairs the coherence stage's after the
// generated ones; a corpus that holds a test pair, or a held-out task type, is refused.
TEST_F(RecipeTest, NliCorporaJoinTheCorpusAndTheCoherencePairs) {
  std::string mnli;
  const char* rows[][3] = {{"neutral", "A cat sits on the mat.", "The cat is old."},
                           {"entailment", "A man opens the fridge.", "Someone opens a fridge."},
                           {"-", "Two dogs run.", "Animals move."},
                           {"contradiction", "The mug is empty.", "The mug is full of water."},
                           {"entailment", "She toasted the bread.", "The bread was toasted."}};
  int id = 0;
  for (const auto& row : rows) {
    mnli += OrderedJson{{"annotator_labels", {row[0]}}, {"genre", "fiction"},
                        {"gold_label", row[0]},         {"pairID", std::to_string(++id) + "n"},
                        {"sentence1", row[1]},          {"sentence1_parse", "(ROOT)"},
                        {"sentence2", row[2]}}
                .dump() +
            "\n";
  }
  write_file_atomic(dir_ / "mnli.jsonl", mnli);
  Json recipe = read_json_file((dir_ / "recipe.json").string());
  recipe["nli_corpora"] = {"mnli.jsonl"};
  write_file_atomic(dir_ / "recipe-nli.json", recipe.dump(2));
  const fs::path out = dir_ / "out";
  const std::string base =
      "recipe " + shell_quote((dir_ / "recipe-nli.json").string()) + " --until coherence --out ";
  auto plan = run_cohex(base + shell_quote(out.string()) + " --dry-run");
  ASSERT_EQ(plan.exit_code, 0) << plan.output;
  EXPECT_NE(plan.output.find("mnli.jsonl -> " + (out / "nli").string()), std::string::npos)
      << plan.output;
  auto r = run_cohex(base + shell_quote(out.string()));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("recipe: nli: 4 pairs from 1 file(s) (4 kept); 1 line(s) without a "
                          "gold label skipped"),
            std::string::npos)
      << r.output;
  const auto nli = data::read_pairs_file((out / "nli/pairs.jsonl").string());
  ASSERT_EQ(nli.size(), 4u);
  EXPECT_EQ(nli[0].label, "N");
  EXPECT_EQ(nli[2].label, "C");
  EXPECT_EQ(nli[2].task_id, "nli:4n");
  const auto generated = data::read_pairs_file((out / "finetune/data/generated.json").string());
  const auto coherence = data::read_pairs_file((out / "coherence-data/train.jsonl").string());
  ASSERT_EQ(coherence.size(), generated.size() + 4);
  EXPECT_EQ(coherence.front().premise, generated.front().premise);
  EXPECT_EQ(coherence.back().hypothesis, "The bread was toasted.");
  EXPECT_NE(read_file(out / "coherence/run_info.json").find("coherence-data/train.jsonl"),
            std::string::npos);
  EXPECT_NE(read_file(out / "pretrain/run_info.json").find("nli/text.jsonl"), std::string::npos);
  const std::string text = read_file(out / "nli/text.jsonl");
  EXPECT_EQ(text.substr(0, text.find('\n')),
            "{\"text\":\"A cat sits on the mat.\",\"text_pair\":\"The cat is old.\"}");

  // nli_max_pairs keeps a seeded sample of the pairs, in file order.
  recipe["nli_max_pairs"] = 2;
  write_file_atomic(dir_ / "recipe-nli.json", recipe.dump(2));
  const fs::path sampled = dir_ / "out-sampled";
  auto two = run_cohex("recipe " + shell_quote((dir_ / "recipe-nli.json").string()) +
                       " --until data --out " + shell_quote(sampled.string()));
  ASSERT_EQ(two.exit_code, 0) << two.output;
  EXPECT_NE(two.output.find("4 pairs from 1 file(s) (2 kept)"), std::string::npos) << two.output;
  const auto sample = data::read_pairs_file((sampled / "nli/pairs.jsonl").string());
  ASSERT_EQ(sample.size(), 2u);
  EXPECT_LT(sample[0].task_id, sample[1].task_id);
  recipe.erase("nli_max_pairs");

  // A test pair in a corpus, and a held-out task type: refused before anything trains.
  const PairRecord test = read_pairs_tsv((dir_ / "split/test.csv").string()).front();
  write_file_atomic(
      dir_ / "leak.jsonl",
      OrderedJson{{"premise", test.premise}, {"hypothesis", test.hypothesis}, {"label", test.label}}
              .dump() +
          "\n");
  write_file_atomic(dir_ / "unseen.jsonl",
                    "{\"premise\": \"p\", \"hypothesis\": \"h\", \"label\": \"E\", \"task_type\": "
                    "\"make salad\"}\n");
  recipe["unseen_task_types"] = {"make salad"};
  for (const char* corpus : {"leak.jsonl", "unseen.jsonl"}) {
    recipe["nli_corpora"] = {corpus};
    write_file_atomic(dir_ / "recipe-nli.json", recipe.dump(2));
    const fs::path other = dir_ / ("out-" + std::string(corpus));
    auto refused = run_cohex(base + shell_quote(other.string()));
    EXPECT_EQ(refused.exit_code, 2) << refused.output;
    const std::string expected = std::string(corpus) == "leak.jsonl"
                                     ? "is a pair of the split's validation or test file"
                                     : "holds out: 1 of \"make salad\"";
    EXPECT_NE(refused.output.find(expected), std::string::npos) << refused.output;
    EXPECT_FALSE(fs::exists(other / "nli/pairs.jsonl"));
    EXPECT_FALSE(fs::exists(other / "vocab"));
  }
}

// A recipe stage is skipped only while its fingerprint (its settings, its inputs by content)
// matches: a changed setting, or a changed input from the stage before, is refused naming it,
// and --retrain makes the stage again instead of skipping it.
class StaleRecipeStages : public RecipeTest {};

TEST_F(StaleRecipeStages, AreRefusedOrRebuiltNeverSkipped) {
  const fs::path out = dir_ / "out";
  const auto until_vocab = [&](const std::string& flags) {
    return run_cohex("recipe " + shell_quote((dir_ / "recipe.json").string()) + " --out " +
                     shell_quote(out.string()) + " --until vocab" + flags);
  };
  ASSERT_EQ(until_vocab("").exit_code, 0);
  auto same = until_vocab("");
  ASSERT_EQ(same.exit_code, 0) << same.output;
  EXPECT_NE(same.output.find("recipe: vocab done"), std::string::npos) << same.output;
  const std::string vocab = read_file(out / "vocab/config.json");

  Json recipe = read_json_file((dir_ / "recipe.json").string());
  recipe["vocab_size"] = 200;
  write_file_atomic(dir_ / "recipe.json", recipe.dump(2));
  auto refused = until_vocab("");
  EXPECT_EQ(refused.exit_code, 2) << refused.output;
  EXPECT_NE(refused.output.find("vocab_size: 300 → 200"), std::string::npos) << refused.output;
  EXPECT_NE(refused.output.find("--retrain"), std::string::npos) << refused.output;
  EXPECT_EQ(read_file(out / "vocab/config.json"), vocab);
  auto rebuilt = until_vocab(" --retrain");
  ASSERT_EQ(rebuilt.exit_code, 0) << rebuilt.output;
  EXPECT_EQ(rebuilt.output.find("recipe: vocab done"), std::string::npos) << rebuilt.output;
  EXPECT_EQ(read_json_file((out / "vocab/fingerprint.json").string()).at("vocab_size"), 200);

  // The generated data changes: its stage is refused, then made again, and the vocabulary
  // trained on it with it.
  recipe["generate"]["count"] = 25;
  write_file_atomic(dir_ / "recipe.json", recipe.dump(2));
  refused = until_vocab("");
  EXPECT_EQ(refused.exit_code, 2) << refused.output;
  EXPECT_NE(refused.output.find("generate.count: 20 → 25"), std::string::npos) << refused.output;
  const std::string vocab_fingerprint = read_file(out / "vocab/fingerprint.json");
  rebuilt = until_vocab(" --retrain");
  ASSERT_EQ(rebuilt.exit_code, 0) << rebuilt.output;
  EXPECT_EQ(rebuilt.output.find("recipe: data done"), std::string::npos) << rebuilt.output;
  EXPECT_EQ(rebuilt.output.find("recipe: vocab done"), std::string::npos) << rebuilt.output;
  EXPECT_NE(read_file(out / "vocab/fingerprint.json"), vocab_fingerprint);
}

}  // namespace
}  // namespace cohex::pipeline
