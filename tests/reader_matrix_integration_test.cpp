// Every file one cohex command writes is read by every command that takes that kind of data,
// chosen by content, not by name; a file of another kind is refused with exit status 2 and a
// message naming the kind found and the kind expected (core/file_kind.h).

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <thread>
#include <vector>

#include "core/file_kind.h"
#include "core/file_util.h"
#include "core/json_fields.h"
#include "core/pair_record.h"
#include "data/pairs.h"
#include "tests/testing.h"

namespace cohex {
namespace {

namespace fs = std::filesystem;
using testing::run_cohex;
using testing::shell_quote;

std::string q(const fs::path& p) { return shell_quote(p.string()); }

fs::path config_path(const std::string& rel) { return testing::source_dir() / "configs" / rel; }

fs::path tiny_model() { return testing::fixtures_dir() / "deberta-v3-tiny"; }

// Runs `cohex -q <args>` and fails the calling test unless it exits 0.
std::string run_ok(const std::string& args) {
  auto r = run_cohex("-q " + args);
  EXPECT_EQ(r.exit_code, 0) << args << "\n" << r.output;
  return r.output;
}

// A train config of the paper's recipe on the tiny DeBERTa fixture: one epoch, short pairs.
fs::path train_config(const fs::path& dir) {
  Json doc = read_json_file(config_path("train/paper.json").string());
  doc["model"]["init"] = tiny_model().string();
  doc["model"]["max_length"] = 64;
  doc["data"] = {{"train", ""}, {"val", ""}, {"test", ""}};
  doc["train"]["epochs"] = 1;
  doc["train"]["threads"] = 1;
  doc["output_dir"] = (dir / "unused-run").string();
  const fs::path path = dir / "train.json";
  write_file_atomic(path, doc.dump(2));
  return path;
}

// `cohex train` with `data` as its training and validation pairs, into `out`.
std::string train_args(const fs::path& config, const fs::path& data, const fs::path& out) {
  return "train --config " + q(config) + " --set data.train=" + q(data) +
         " --set data.val=" + q(data) + " --set output_dir=" + q(out);
}

// A CounterFactual file for split: the authors' RoboFail file beside it.
std::string split_args(const fs::path& rf, const fs::path& cf, const fs::path& out) {
  return "split --rf " + q(rf) + " --cf " + q(cf) + " --out " + q(out);
}

TEST(TrustAtTheSeams, DatagenJsonLinesAreReadByEveryCommand) {
  const fs::path dir = testing::make_temp_dir("seams-jsonl");
  const fs::path rf = testing::coexp_dir() / "RoboFail_generated_w_SRL.json";
  const fs::path config = train_config(dir);
  struct Source {
    std::string name;
    fs::path config;
    int count;
  };
  for (const Source& s : {Source{"scale", config_path("datagen/all-tasks-scale.json"), 300},
                          Source{"plain", config_path("datagen/paper-cf.json"), 30}}) {
    SCOPED_TRACE(s.name);
    const fs::path jsonl = dir / (s.name + ".jsonl");
    run_ok("datagen --config " + q(s.config) + " --count " + std::to_string(s.count) + " --out " +
           q(jsonl));
    ASSERT_EQ(detect_file_kind(jsonl.string()), FileKind::kTripletsLines);
    // One record a line, as the .jsonl name says, for a plain config as for a "scale" one.
    EXPECT_EQ(split_lines(read_file(jsonl)).size(), static_cast<size_t>(s.count) + 1);

    const Json stats = parse_json(run_ok("data stats --json " + q(jsonl)), "stats");
    EXPECT_EQ(stats.at("kind"), "triplets");
    EXPECT_EQ(stats.at("records"), s.count);
    const fs::path rules = dir / (s.name + "-rules.jsonl");
    run_ok("rules --data " + q(jsonl) + " --out " + q(rules));
    EXPECT_EQ(split_lines(read_file(rules)).size(), 2 * static_cast<size_t>(s.count) + 1);
    const std::string eval = run_ok("eval --data " + q(jsonl) + " --predictions " + q(rules) +
                                    " --out " + q(dir / (s.name + "-eval")));
    EXPECT_NE(eval.find(fmt::format("all                    n = {:>4}", 2 * s.count)),
              std::string::npos)
        << eval;
    run_ok(split_args(rf, jsonl, dir / (s.name + "-split")));
    EXPECT_TRUE(fs::exists(dir / (s.name + "-split") / "train.csv"));
  }
  // Training reads the pairs of a (plain) datagen JSON Lines file.
  const fs::path run = dir / "run";
  run_ok(train_args(config, dir / "plain.jsonl", run));
  EXPECT_EQ(read_json_file((run / "metrics.json").string()).at("best").at("val").at("n"), 60);
}

// One file a writer produced, with the kind it must be read as.
struct Written {
  std::string writer;  // the command that wrote it
  fs::path path;
  FileKind kind;
};

// A reader: a command line taking one file by a flag or key, and the kinds it accepts.
struct Reader {
  std::string name;                                     // e.g. "eval --predictions"
  std::string role;                                     // the flag in its messages ("": none)
  std::string expected;                                 // what it says it expects
  std::vector<FileKind> accepts;                        // the kinds it reads
  std::function<std::string(const fs::path&)> command;  // its arguments for one file
  std::string read_but = "";  // when set, a file it accepts is read and then refused for its
                              // content with this message (exit 2), not for its kind
};

// Runs `cohex -q <args>` for every element of `args`, a few at a time (each run is a process
// that spends most of its second loading LibTorch), and returns the results in order.
std::vector<testing::CommandResult> run_side_by_side(const std::vector<std::string>& args) {
  std::vector<testing::CommandResult> results(args.size());
  std::atomic<size_t> next{0};
  std::vector<std::thread> workers;
  for (int w = 0; w < 3; ++w) {
    workers.emplace_back([&] {
      for (size_t i; (i = next++) < args.size();) results[i] = run_cohex("-q " + args[i]);
    });
  }
  for (std::thread& t : workers) t.join();
  return results;
}

// A predictions file of one {"label": "N"} per pair of `data` (one line when it holds none
// that cohex reads), so that `eval --data data` gets as far as reading its data.
fs::path predictions_for(const fs::path& data, const fs::path& out) {
  size_t n = 1;
  try {
    n = data::read_pairs_file(data.string()).size();
  } catch (const UserError&) {
  }
  std::string lines;
  for (size_t i = 0; i < n; ++i) lines += "{\"label\": \"N\"}\n";
  write_file_atomic(out, lines);
  return out;
}

TEST(TrustAtTheSeams, EveryFileOneCommandWritesIsReadByTheNext) {
  const fs::path dir = testing::make_temp_dir("seams-matrix");
  const fs::path rf = testing::coexp_dir() / "RoboFail_generated_w_SRL.json";
  const fs::path config = train_config(dir);

  // The writers. rules, predict and eval --model label the split's val.csv (17 pairs).
  const fs::path array = dir / "cf.json", lines = dir / "cf.jsonl", episodes = dir / "ep.json";
  const std::string plain = "datagen --config " + q(config_path("datagen/paper-cf.json"));
  run_ok(plain + " --count 16 --out " + q(array));
  run_ok(plain + " --count 16 --out " + q(lines));
  run_ok(plain + " --count 2 --episodes --out " + q(episodes));
  run_ok(split_args(rf, lines, dir / "split"));
  const fs::path split_tsv = dir / "split" / "val.csv";
  const fs::path pairs_jsonl = dir / "pairs.jsonl";  // labelled pairs as recipe writes them
  write_file_atomic(pairs_jsonl, format_pairs_jsonl(read_pairs_tsv(split_tsv.string())));
  const fs::path rules = dir / "rules.jsonl";
  run_ok("rules --data " + q(split_tsv) + " --out " + q(rules));
  const fs::path predicted = dir / "predict.jsonl";
  run_ok("predict --model " + q(tiny_model()) + " --data " + q(split_tsv) + " --out " +
         q(predicted));
  run_ok("eval --data " + q(split_tsv) + " --model " + q(tiny_model()) + " --out " +
         q(dir / "eval"));
  const fs::path eval_predictions = dir / "eval" / "predictions.jsonl";
  const fs::path report = dir / "eval" / "report.json";
  const fs::path csv = dir / "table.csv";
  write_file_atomic(csv, "task_id,label\nboilWater-1,E\n");

  const std::vector<Written> written = {
      {"datagen (.json)", array, FileKind::kTripletsArray},
      {"datagen (.jsonl)", lines, FileKind::kTripletsLines},
      {"datagen --episodes", episodes, FileKind::kEpisodes},
      {"split", split_tsv, FileKind::kSplitTsv},
      {"format_pairs_jsonl (recipe)", pairs_jsonl, FileKind::kPairsJsonl},
      {"rules", rules, FileKind::kPredictions},
      {"predict", predicted, FileKind::kPredictions},
      {"eval --model", eval_predictions, FileKind::kPredictions},
      {"eval (report.json)", report, FileKind::kEvalReport},
      {"a spreadsheet export", csv, FileKind::kCsv},
  };
  for (const Written& w : written) {
    EXPECT_EQ(detect_file_kind(w.path.string()), w.kind)
        << w.writer << " wrote " << w.path << ", read as " << file_kind_name(w.kind);
  }

  const std::vector<FileKind> pairs = {FileKind::kTripletsArray, FileKind::kTripletsLines,
                                       FileKind::kSplitTsv, FileKind::kPairsJsonl};
  const std::vector<FileKind> triplets = {FileKind::kTripletsArray, FileKind::kTripletsLines};
  int out = 0;  // a fresh output path per run
  auto fresh = [&] { return dir / ("out-" + std::to_string(++out)); };
  const std::vector<Reader> readers = {
      {"data stats", "data stats", kExpectedPairs, pairs,
       [](const fs::path& f) { return "data stats " + q(f); }},
      {"rules --data", "--data", kExpectedPairs, pairs,
       [&](const fs::path& f) { return "rules --data " + q(f) + " --out " + q(fresh()); }},
      {"eval --data", "--data", kExpectedPairs, pairs,
       [&](const fs::path& f) {
         return "eval --data " + q(f) + " --predictions " + q(predictions_for(f, fresh())) +
                " --out " + q(fresh());
       }},
      {"eval --predictions",
       "--predictions",
       kExpectedPredictions,
       {FileKind::kPredictions},
       [&](const fs::path& f) {
         return "eval --data " + q(split_tsv) + " --predictions " + q(f) + " --out " + q(fresh());
       }},
      {"split --cf", "--cf", kExpectedTriplets, triplets,
       [&](const fs::path& f) { return split_args(rf, f, fresh()); }},
      {"split --rf", "--rf", kExpectedTriplets, triplets,
       [&](const fs::path& f) { return split_args(f, array, fresh()); },
       "records has a \"comment\""},  // generated triplets have no annotator's comment
      {"predict --data", "--data", kExpectedTextPairs, pairs,
       [&](const fs::path& f) {
         return "predict --model " + q(tiny_model()) + " --data " + q(f) + " --out " + q(fresh());
       }},
      {"tokenize --data", "--data", kExpectedTextPairs, pairs,
       [&](const fs::path& f) {
         return "tokenize --model " + q(tiny_model()) + " --data " + q(f);
       }},
      {"explain --episode",
       "--episode",
       kExpectedEpisodes,
       {FileKind::kEpisodes},
       [&](const fs::path& f) {
         return "explain --episode " + q(f) + " --model " + q(tiny_model()) + " --out " +
                q(fresh());
       }},
      {"train data.train/val", "", kExpectedPairs, pairs,
       [&](const fs::path& f) { return train_args(config, f, fresh()); }},
  };

  // Every accepted (writer, reader) pair runs; a refused kind runs once per reader, from the
  // first writer of that kind.
  struct Case {
    const Written* file;
    const Reader* reader;
    bool accepted;
  };
  std::vector<Case> cases;
  std::vector<std::string> commands;
  for (const Reader& reader : readers) {
    std::vector<FileKind> refused;
    for (const Written& w : written) {
      const auto& ok = reader.accepts;
      const bool accepted = std::find(ok.begin(), ok.end(), w.kind) != ok.end();
      if (!accepted && std::find(refused.begin(), refused.end(), w.kind) != refused.end()) {
        std::printf("[matrix] %-28s -> %-21s refused (its kind ran above)\n", w.writer.c_str(),
                    reader.name.c_str());
        continue;
      }
      if (!accepted) refused.push_back(w.kind);
      cases.push_back({&w, &reader, accepted});
      commands.push_back(reader.command(w.path));
    }
  }
  const std::vector<testing::CommandResult> results = run_side_by_side(commands);
  for (size_t i = 0; i < cases.size(); ++i) {
    const Written& w = *cases[i].file;
    const Reader& reader = *cases[i].reader;
    const testing::CommandResult& r = results[i];
    const std::string pair = w.writer + " -> " + reader.name;
    std::printf("[matrix] %-28s -> %-21s %s\n", w.writer.c_str(), reader.name.c_str(),
                cases[i].accepted ? "read" : "refused");
    if (cases[i].accepted) {
      EXPECT_EQ(r.exit_code, reader.read_but.empty() ? 0 : 2) << pair << "\n" << r.output;
      EXPECT_NE(r.output.find(reader.read_but), std::string::npos) << pair << "\n" << r.output;
      EXPECT_EQ(r.output.find(" expects "), std::string::npos) << pair << "\n" << r.output;
      continue;
    }
    EXPECT_EQ(r.exit_code, 2) << pair << "\n" << r.output;
    const std::string message =
        wrong_kind_message(w.path.string(), w.kind, reader.role, reader.expected);
    EXPECT_NE(r.output.find(message), std::string::npos)
        << pair << ": expected \"" << message << "\"\n"
        << r.output;
  }
}

TEST(TrustAtTheSeams, WrongKindFilesAreNamedByWhatTheyLookLike) {
  const fs::path dir = testing::make_temp_dir("seams-kinds");
  const fs::path csv = dir / "robofail.csv";
  write_file_atomic(csv, "task_id,label\nboilWater-1,E\n");
  const fs::path cf = dir / "s.json";
  run_ok("datagen --config " + q(config_path("datagen/paper-cf.json")) + " --count 4 --out " +
         q(cf));

  auto r = run_cohex(split_args(csv, cf, dir / "split"));
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find(csv.string() + " is a comma-separated (CSV) file; --rf expects a "
                                         "datagen triplets file"),
            std::string::npos)
      << r.output;

  const fs::path test_csv = testing::coexp_dir() / "preprocessed" / "test.csv";
  r = run_cohex("eval --data " + q(test_csv) + " --predictions " + q(cf) + " --out " +
                q(dir / "eval"));
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find(cf.string() +
                          " is a datagen triplets file (JSON array); --predictions expects a "
                          "predictions JSON Lines file (from cohex predict, cohex eval or cohex "
                          "rules)"),
            std::string::npos)
      << r.output;
  EXPECT_FALSE(fs::exists(dir / "eval"));

  const fs::path nowhere = dir / "no-such-run";
  r = run_cohex("export --checkpoint " + q(nowhere) + " --out " + q(dir / "export"));
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("--checkpoint " + nowhere.string() + ": no such folder"),
            std::string::npos)
      << r.output;
  EXPECT_EQ(r.output.find("config.json"), std::string::npos) << r.output;

  // Of the families that do not fit, the message names the one that limits the count: at
  // 20000 records action-failed_e (714 plan pairs) is short too, but dropped (210) is the limit.
  Json small = read_json_file(config_path("datagen/paper-cf.json").string());
  small["tasks_dir"] = config_path("tasks").string();
  small["tasks"] = {"boil water"};
  small.erase("task_weights");
  const fs::path small_path = dir / "small.json";
  write_file_atomic(small_path, small.dump(1));
  r = run_cohex("datagen --config " + q(small_path) + " --count 20000 --out " +
                q(dir / "beyond.json"));
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("(dropped_e and dropped_c ask for"), std::string::npos) << r.output;
}

}  // namespace
}  // namespace cohex
