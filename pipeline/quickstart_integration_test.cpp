// `cohex quickstart` end to end at a reduced size (150 triplets, one epoch): every artefact is
// written where the README says and parses, the vocabulary has DeBERTa-v3's special ids, the
// unseen task types appear only in test, the printed tables are those of report.json, and a
// folder that is not a previous quickstart is never replaced.

#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <set>
#include <sstream>

#include "core/file_util.h"
#include "core/json_fields.h"
#include "core/pair_record.h"
#include "data/dataset.h"
#include "data/pairs.h"
#include "eval/report.h"
#include "model/sentencepiece.h"
#include "model/tokenizer.h"
#include "tests/testing.h"
#include "tests/xml_check.h"

namespace cohex {
namespace {
namespace fs = std::filesystem;
using testing::run_cohex;
using testing::shell_quote;

const std::set<std::string> kUnseen = {"make salad", "warm water", "store egg"};

std::vector<Json> jsonl(const fs::path& path) {
  std::vector<Json> lines;
  std::istringstream in(read_file(path));
  std::string line;
  while (std::getline(in, line)) lines.push_back(parse_json(line, path.string()));
  return lines;
}

// Checks one track's folder (generated/ or paper-split/): vocabulary, model, log, reports.
void check_track(const fs::path& dir, long long min_test_pairs) {
  SCOPED_TRACE(dir.string());
  // The vocabulary: DeBERTa-v3's special ids, [MASK] after the pieces.
  const fs::path vocab = dir / "vocab";
  model::SentencePiece spm(vocab / "spm.model");
  EXPECT_EQ(spm.id_to_piece(0), "[PAD]");
  EXPECT_EQ(spm.id_to_piece(1), "[CLS]");
  EXPECT_EQ(spm.id_to_piece(2), "[SEP]");
  EXPECT_EQ(spm.id_to_piece(3), "[UNK]");
  EXPECT_GT(spm.piece_size(), 50);
  Json tok_config = read_json_file((vocab / "tokenizer_config.json").string());
  EXPECT_EQ(tok_config.at("tokenizer_class"), "DebertaV2Tokenizer");
  EXPECT_TRUE(fs::exists(vocab / "special_tokens_map.json"));

  // The checkpoint the report evaluates: a Hugging Face folder of the DeBERTa-v3 architecture
  // whose embedding rows cover the vocabulary plus [MASK].
  const fs::path best = dir / "train" / "best";
  Json config = read_json_file((best / "config.json").string());
  EXPECT_EQ(config.at("model_type"), "deberta-v2");
  EXPECT_EQ(config.at("architectures").at(0), "DebertaV2ForSequenceClassification");
  EXPECT_EQ(config.at("vocab_size").get<long long>(), spm.piece_size() + 1);
  EXPECT_TRUE(config.at("relative_attention").get<bool>());
  EXPECT_TRUE(config.at("share_att_key").get<bool>());
  EXPECT_EQ(config.at("position_buckets").get<int>(), 256);
  EXPECT_EQ(config.at("id2label").size(), 3u);
  EXPECT_GT(fs::file_size(best / "model.safetensors"), 100000u);
  EXPECT_TRUE(fs::exists(dir / "train" / "final" / "config.json"));
  auto tokenizer = model::load_tokenizer(best);
  model::Encoding e = tokenizer->encode_pair("Robot attempts to pick up pot.", "The pot fell.", 0);
  ASSERT_GE(e.input_ids.size(), 5u);
  EXPECT_EQ(e.input_ids.front(), 1);  // [CLS]
  EXPECT_EQ(e.input_ids.back(), 2);   // [SEP]
  EXPECT_EQ(tokenizer->pad_id(), 0);

  // One epoch: step lines with finite losses, then one validation line.
  std::vector<Json> log = jsonl(dir / "train" / "train_log.jsonl");
  ASSERT_GE(log.size(), 2u);
  EXPECT_EQ(log.front().at("step").get<long long>(), 1);
  EXPECT_GT(log.front().at("loss").get<double>(), 0.5);  // a fresh 3-way head: about ln 3
  EXPECT_EQ(log.back().at("eval"), "val");
  Json metrics = read_json_file((dir / "train" / "metrics.json").string());
  EXPECT_EQ(metrics.at("steps").get<long long>(), log.back().at("step").get<long long>());

  // The report: every subset, sizes that add up, charts that parse.
  const fs::path ev = dir / "eval";
  eval::EvalResult report =
      eval::parse_report_json(read_json_file((ev / "report.json").string()), "report.json");
  const eval::Metrics& all = report.subset("all");
  EXPECT_GE(all.n, min_test_pairs);
  EXPECT_EQ(report.subset("plan").n + report.subset("observation").n, all.n);
  EXPECT_GT(report.subset("unseen").n, 0);
  EXPECT_GE(all.macro_f1, 0.0);
  EXPECT_LE(all.macro_f1, 1.0);
  const std::string md = read_file(ev / "report.md");
  for (const char* t : {"Table I:", "Table II:", "Table III:", "Table IV:"}) {
    EXPECT_NE(md.find(t), std::string::npos) << t;
  }
  for (const char* svg : {"confusion.svg", "f1.svg"}) {
    std::string root;
    EXPECT_EQ(testing::xml_well_formedness_error(read_file(ev / svg), &root), "") << svg;
    EXPECT_EQ(root, "svg") << svg;
  }
  EXPECT_EQ(jsonl(ev / "predictions.jsonl").size(), static_cast<size_t>(all.n));

  // The baseline predicts one label everywhere: its confusion matrix has one non-zero column.
  Json baseline = read_json_file((dir / "baseline.json").string());
  const std::string label = baseline.at("label");
  eval::EvalResult base = eval::parse_report_json(baseline.at("report"), "baseline.json");
  const int col = static_cast<int>(*parse_coherence(label));
  long long in_col = 0;
  for (int g = 0; g < kNumCoherence; ++g) in_col += base.subset("all").confusion[g][col];
  EXPECT_EQ(in_col, base.subset("all").n);
  EXPECT_EQ(base.subset("all").n, all.n);
}

TEST(QuickstartIntegration, ReducedRunWritesEveryArtefact) {
  const fs::path tmp = testing::make_temp_dir("quickstart-it");
  const fs::path out = tmp / "qs";
  const auto started = std::chrono::steady_clock::now();
  auto r = run_cohex("--threads 2 quickstart --out " + shell_quote(out.string()) +
                     " --count 150 --epochs 1 --max-train-pairs 200");
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_LT(seconds, 120.0) << "the reduced quickstart must stay CI-sized";

  // What it prints: the four tables with the baseline beside our row, the from-scratch
  // statement and the paper's command.
  for (const char* s : {"Table I:", "Table II:", "Table III:", "Table IV:", "majority class",
                        "trained from scratch", "configs/paper/all.json --models-dir models",
                        "Paper split: macro-F1", "Generated data: macro-F1"}) {
    EXPECT_NE(r.output.find(s), std::string::npos) << s << "\n" << r.output;
  }
  EXPECT_EQ(read_file(out / "quickstart.md").find("# cohex quickstart"), 0u);
  for (const auto& e : fs::directory_iterator(tmp)) {
    EXPECT_EQ(e.path().filename().string().find(".qs.tmp"), std::string::npos)
        << "temporary folder left behind: " << e.path();
  }
  // The paths recorded inside (report.md, run_info.json, trainer_state.json, ...) are
  // the final ones, never the temporary folder the quickstart was built in.
  int recorded = 0;
  for (const auto& e : fs::recursive_directory_iterator(out)) {
    const std::string ext = e.path().extension().string();
    if (!e.is_regular_file() || (ext != ".json" && ext != ".md" && ext != ".jsonl")) continue;
    ++recorded;
    EXPECT_EQ(read_file(e.path()).find(".qs.tmp"), std::string::npos)
        << e.path() << " cites the temporary folder";
  }
  EXPECT_GT(recorded, 10);

  // The generated data: ten task types, the three unseen ones only in test.
  const fs::path gen = out / "generated";
  auto triplets = data::read_triplets_json((gen / "dataset.json").string());
  EXPECT_EQ(triplets.size(), 150u);
  std::set<std::string> types;
  for (const auto& t : triplets) types.insert(data::task_type_of(t.task_id));
  EXPECT_EQ(types.size(), 10u);
  auto train = read_pairs_tsv((gen / "data" / "train.csv").string());
  auto val = read_pairs_tsv((gen / "data" / "val.csv").string());
  auto test = read_pairs_tsv((gen / "data" / "test.csv").string());
  EXPECT_EQ(train.size() + val.size() + test.size(), 300u);
  for (const auto& p : train) EXPECT_EQ(kUnseen.count(p.task_type), 0u) << p.task_id;
  for (const auto& p : val) EXPECT_EQ(kUnseen.count(p.task_type), 0u) << p.task_id;
  size_t unseen_in_test = 0;
  for (const auto& p : test) unseen_in_test += kUnseen.count(p.task_type);
  EXPECT_GT(unseen_in_test, 0u);

  check_track(gen, static_cast<long long>(test.size()));
  // The authors' data is present in CI (the suite requires it), so the paper split ran too.
  testing::coexp_dir();
  check_track(out / "paper-split", 364);

  // Provenance and the summary.
  Json info = read_json_file((out / "run_info.json").string());
  EXPECT_FALSE(info.at("git_commit").get<std::string>().empty());
  EXPECT_EQ(info.at("config").at("count"), 150);
  EXPECT_EQ(info.at("config").at("epochs"), 1);
  Json summary = read_json_file((out / "quickstart.json").string());
  ASSERT_EQ(summary.at("tracks").size(), 2u);
  eval::EvalResult gen_report = eval::parse_report_json(
      read_json_file((gen / "eval" / "report.json").string()), "report.json");
  EXPECT_DOUBLE_EQ(summary.at("tracks").at(0).at("test_macro_f1").at("all").get<double>(),
                   gen_report.macro_f1());
  EXPECT_EQ(summary.at("tracks").at(1).at("epochs"), 1);
  // The paper split's training pairs were sampled down to the cap, stratified by label.
  auto sample = read_pairs_tsv((out / "paper-split" / "data" / "train-sample.csv").string());
  EXPECT_LE(sample.size(), 201u);
  EXPECT_GE(sample.size(), 190u);
  EXPECT_EQ(summary.at("tracks").at(1).at("pairs").at("train").get<size_t>(), sample.size());

  // A re-run replaces a previous quickstart as a whole (here without the paper split).
  auto again = run_cohex("quickstart --out " + shell_quote(out.string()) +
                         " --count 100 --epochs 1 --no-paper-split");
  ASSERT_EQ(again.exit_code, 0) << again.output;
  EXPECT_NE(again.output.find("The paper's split was not run"), std::string::npos);
  EXPECT_FALSE(fs::exists(out / "paper-split"));
  EXPECT_EQ(data::read_triplets_json((gen / "dataset.json").string()).size(), 100u);
}

TEST(QuickstartIntegration, RefusesAFolderThatIsNotAQuickstart) {
  const fs::path out = testing::make_temp_dir("quickstart-foreign");
  write_file_atomic(out / "notes.txt", "mine\n");
  auto r = run_cohex("quickstart --out " + shell_quote(out.string()) + " --count 100");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("notes.txt"), std::string::npos) << r.output;
  EXPECT_EQ(read_file(out / "notes.txt"), "mine\n");
  EXPECT_FALSE(fs::exists(out / "generated"));
}

TEST(QuickstartIntegration, ConfigErrorsNameTheKey) {
  const fs::path dir = testing::make_temp_dir("quickstart-config");
  const fs::path configs = testing::source_dir() / "configs";
  Json doc = read_json_file((configs / "quickstart.json").string());
  doc["datagen"] = (configs / "datagen" / "all-tasks.json").string();
  doc["architecture"] = (configs / "models" / "deberta-v3-quickstart.json").string();
  doc["recipe"] = (configs / "train" / "paper.json").string();
  doc["epochz"] = 3;
  write_file_atomic(dir / "bad.json", doc.dump());
  auto r = run_cohex("quickstart --config " + shell_quote((dir / "bad.json").string()) + " --out " +
                     shell_quote((dir / "qs").string()));
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("bad.json"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("epochz"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir / "qs"));

  doc.erase("epochz");
  doc["architecture"] = (dir / "missing.json").string();
  write_file_atomic(dir / "bad.json", doc.dump());
  r = run_cohex("quickstart --config " + shell_quote((dir / "bad.json").string()) + " --out " +
                shell_quote((dir / "qs").string()));
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("missing.json"), std::string::npos) << r.output;
}

// The first line says what the run will do. With --count and --epochs nothing comes from the
// budget, so the line names no budget; without --count the budget chooses the triplet count,
// and the line says so (a datagen config that fails right after the line keeps that run short).
TEST(TrustAtTheSeams, QuickstartsFirstLineSaysWhatItWillRun) {
  const fs::path tmp = testing::make_temp_dir("quickstart-first-line");
  auto first_line = [](const std::string& output) {
    std::istringstream in(output);
    for (std::string line; std::getline(in, line);) {
      if (line.rfind("quickstart: ", 0) == 0) return line;
    }
    return std::string();
  };
  auto r = run_cohex("quickstart --out " + shell_quote((tmp / "qs").string()) +
                     " --count 100 --epochs 1 --no-paper-split --max-train-pairs 60");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string line = first_line(r.output);
  EXPECT_NE(line.find("100 generated triplets (1 epoch)"), std::string::npos) << line;
  EXPECT_EQ(line.find("budget"), std::string::npos) << line;
  EXPECT_EQ(line.find("scale"), std::string::npos) << line;
  EXPECT_EQ(line.find("paper"), std::string::npos) << line;
  // What it said is what it ran.
  EXPECT_EQ(data::read_triplets_json((tmp / "qs" / "generated" / "dataset.json").string()).size(),
            100u);
  Json summary = read_json_file((tmp / "qs" / "quickstart.json").string());
  ASSERT_EQ(summary.at("tracks").size(), 1u);
  EXPECT_EQ(summary.at("tracks").at(0).at("epochs"), 1);

  const fs::path configs = testing::source_dir() / "configs";
  Json doc = read_json_file((configs / "quickstart.json").string());
  doc["datagen"] = (tmp / "bad-datagen.json").string();
  doc["architecture"] = (configs / "models" / "deberta-v3-quickstart.json").string();
  doc["recipe"] = (configs / "train" / "paper.json").string();
  write_file_atomic(tmp / "bad-datagen.json", "{ not JSON");
  write_file_atomic(tmp / "qs.json", doc.dump());
  r = run_cohex("quickstart --config " + shell_quote((tmp / "qs.json").string()) + " --out " +
                shell_quote((tmp / "budget").string()) +
                " --minutes 2 --epochs 1 --no-paper-split");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  const std::string budget_line = first_line(r.output);
  EXPECT_NE(budget_line.find("400 generated triplets (1 epoch)"), std::string::npos) << budget_line;
  EXPECT_NE(budget_line.find("the triplet count from the budget of 2 min (scale 0.20)"),
            std::string::npos)
      << budget_line;
}

}  // namespace
}  // namespace cohex
