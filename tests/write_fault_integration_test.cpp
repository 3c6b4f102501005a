// The write-fault walk. Each command that writes outputs users keep (train's
// checkpoints, export, eval, quickstart) is run once with COHEX_FAULT_INJECT=0 to list its
// file-system operations, then again with a fault (ENOSPC or EIO) at each chosen operation. After
// every fault: exit status 2 with the system's reason on the error line; no temporary left; the
// previous output exactly as it was, or (past the final rename) the whole new one; for train,
// every checkpoint on disk whole, and --resume finishing with the same weights as a run that
// never failed.
//
// Which operations: by default the first one at each distinct written path (numbers and
// temporary suffixes ignored: checkpoint-3 and checkpoint-6 are one path) and the last one of
// the run, which keeps the walk near two minutes; the unit test core/fault_injection_test.cpp
// walks every operation inside one file and one folder write. COHEX_FAULT_WALK=all walks every
// operation of every command (docs/reliability.md, "Faults on write").

#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <functional>
#include <map>
#include <regex>
#include <set>
#include <string>
#include <vector>

#include "core/file_util.h"
#include "core/json_fields.h"
#include "tests/command.h"
#include "tests/testing.h"

namespace cohex {
namespace {
namespace fs = std::filesystem;
using testing::shell_quote;

// One operation of a run, as COHEX_FAULT_INJECT=0 lists it.
struct Point {
  long n = 0;
  std::string op, path;
};

testing::CommandResult run_with_fault(const std::string& value, const std::string& args) {
  return testing::run_command("COHEX_FAULT_INJECT=" + value + " " +
                              shell_quote(testing::cohex_program()) + " " + args);
}

std::vector<Point> points_of(const std::string& output) {
  static const std::regex line("cohex: fault point ([0-9]+): ([a-z]+) (.*)");
  std::vector<Point> points;
  for (const std::string& l : split_lines(output)) {
    std::smatch m;
    if (std::regex_match(l, m, line)) points.push_back({std::stol(m[1]), m[2], m[3]});
  }
  return points;
}

// A written path with what differs between runs and between steps taken out: temporary
// suffixes, the dot of a temporary's name, numbers.
std::string site_of(const std::string& path) {
  static const std::regex tmp("\\.tmp-[0-9]+-[0-9]+");
  static const std::regex dot("/\\.+");
  static const std::regex digits("[0-9]+");
  std::string s = std::regex_replace(path, tmp, "");
  s = std::regex_replace(s, dot, "/");
  return std::regex_replace(s, digits, "N");
}

std::vector<long> chosen(const std::vector<Point>& points) {
  std::vector<long> picked;
  const char* mode = std::getenv("COHEX_FAULT_WALK");
  const bool all = mode != nullptr && std::string(mode) == "all";
  std::set<std::string> seen;
  for (const Point& p : points) {
    if (all || seen.insert(site_of(p.path)).second || p.n == points.back().n) {
      picked.push_back(p.n);
    }
  }
  return picked;
}

// Every file under `dir` (relative path -> content); empty if `dir` is absent.
std::map<std::string, std::string> snapshot(const fs::path& dir) {
  std::map<std::string, std::string> files;
  if (!fs::exists(dir)) return files;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (e.is_regular_file()) files[fs::relative(e.path(), dir).string()] = read_file(e.path());
  }
  return files;
}

std::set<std::string> layout(const std::map<std::string, std::string>& files) {
  std::set<std::string> names;
  for (const auto& [name, content] : files) names.insert(name);
  return names;
}

// What a fault may never leave: a cohex temporary anywhere under `dir`.
std::vector<std::string> temporaries(const fs::path& dir) {
  std::vector<std::string> found;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (e.path().filename().string().find(".tmp-") != std::string::npos) {
      found.push_back(e.path().string());
    }
  }
  return found;
}

// Every .json file of `files` parses (a whole output, not one cut short).
void expect_json_parses(const std::map<std::string, std::string>& files) {
  for (const auto& [name, content] : files) {
    if (name.size() > 5 && name.substr(name.size() - 5) == ".json") {
      EXPECT_TRUE(Json::accept(content)) << name;
    }
  }
}

const char* error_name(size_t i) { return i % 2 ? "EIO" : "ENOSPC"; }
const char* error_text(size_t i) { return std::strerror(i % 2 ? EIO : ENOSPC); }

// The fault at point `n` (the i-th chosen) was reached and reported as a clean UserError.
void expect_reported(const testing::CommandResult& r, long n, size_t i) {
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("fault injected at point " + std::to_string(n) + ":"), std::string::npos)
      << r.output;
  const size_t error = r.output.find("cohex: error: ");
  ASSERT_NE(error, std::string::npos) << r.output;
  const std::string line = r.output.substr(error, r.output.find('\n', error) - error);
  EXPECT_NE(line.find(error_text(i)), std::string::npos) << line;
}

// Runs `body` once per chosen point n (the i-th chosen), with the COHEX_FAULT_INJECT value that
// fails it: ENOSPC and EIO in turn.
void for_each_fault(const std::vector<Point>& points,
                    const std::function<void(long n, size_t i, const std::string& fault)>& body) {
  const std::vector<long> picked = chosen(points);
  std::printf("write-fault walk: %zu of %zu operations\n", picked.size(), points.size());
  for (size_t i = 0; i < picked.size(); ++i) {
    const long n = picked[i];
    SCOPED_TRACE("fault at point " + std::to_string(n) + " of " + std::to_string(points.size()) +
                 ": " + points[n - 1].op + " " + points[n - 1].path);
    body(n, i, std::to_string(n) + ":" + error_name(i));
  }
}

// Walks a command that replaces its whole output folder (eval, export, quickstart): `args`
// writes to `out`, which holds a previous output before every faulted run.
void walk_folder_command(const std::string& args, const fs::path& out) {
  const fs::path parent = out.parent_path();
  auto reference = run_with_fault("0", args);
  ASSERT_EQ(reference.exit_code, 0) << reference.output;
  const std::vector<Point> points = points_of(reference.output);
  ASSERT_GT(points.size(), 5u) << reference.output;
  const auto whole = layout(snapshot(out));
  for_each_fault(points, [&](long n, size_t i, const std::string& fault) {
    const auto before = snapshot(out);
    auto r = run_with_fault(fault, args);
    expect_reported(r, n, i);
    EXPECT_EQ(temporaries(parent), std::vector<std::string>{});
    const auto after = snapshot(out);
    if (after != before) {
      // Only past the rename that puts the new folder in place: then it is whole.
      EXPECT_EQ(layout(after), whole);
      expect_json_parses(after);
    }
  });
  // After all that, a plain run still succeeds and leaves nothing behind.
  auto last = testing::run_cohex(args);
  EXPECT_EQ(last.exit_code, 0) << last.output;
  EXPECT_EQ(temporaries(parent), std::vector<std::string>{});
  EXPECT_EQ(layout(snapshot(out)), whole);
}

const fs::path& inputs() {
  static fs::path dir;
  if (!dir.empty()) return dir;
  dir = testing::make_temp_dir("write-fault-inputs");
  const fs::path split = testing::coexp_dir() / "preprocessed";
  fs::copy_file(split / "test.csv", dir / "test.csv");
  // Small train/val splits: the first rows of the authors' files.
  for (const auto& [name, rows] :
       {std::pair<const char*, size_t>{"train.csv", 25}, {"val.csv", 13}}) {
    const std::vector<std::string> lines = split_lines(read_file(split / name));
    std::string text;
    for (size_t i = 0; i < rows && i < lines.size(); ++i) text += lines[i] + "\n";
    write_file_atomic(dir / name, text);
  }
  const std::vector<std::string> test = split_lines(read_file(dir / "test.csv"));
  std::string preds;
  for (size_t i = 1; i < test.size(); ++i) {
    if (!test[i].empty()) preds += "{\"label\": \"N\"}\n";
  }
  write_file_atomic(dir / "predictions.jsonl", preds);
  Json train = {
      {"model",
       {{"init", (testing::fixtures_dir() / "deberta-v3-tiny").string()}, {"max_length", 64}}},
      {"data",
       {{"train", (dir / "train.csv").string()},
        {"val", (dir / "val.csv").string()},
        {"test", ""}}},
      {"train", {{"epochs", 2}, {"batch_size", 8}, {"threads", 1}}},
      {"output_dir", (dir / "unused").string()}};
  write_file_atomic(dir / "train.json", train.dump(2));
  return dir;
}

TEST(WriteFaults, EvalKeepsThePreviousReportOrWritesAWholeOne) {
  const fs::path in = inputs();
  const fs::path out = testing::make_temp_dir("write-fault-eval") / "report";
  walk_folder_command("eval --data " + shell_quote((in / "test.csv").string()) + " --predictions " +
                          shell_quote((in / "predictions.jsonl").string()) + " --out " +
                          shell_quote(out.string()),
                      out);
}

TEST(WriteFaults, ExportKeepsThePreviousExportOrWritesAWholeOne) {
  const fs::path out = testing::make_temp_dir("write-fault-export") / "exported";
  walk_folder_command("export --checkpoint " +
                          shell_quote((testing::fixtures_dir() / "deberta-v3-tiny").string()) +
                          " --out " + shell_quote(out.string()),
                      out);
}

// 40 triplets: a quickstart that still writes every file a larger one writes (the same 277
// operations as at 100), in two thirds of the time per faulted run.
TEST(WriteFaults, QuickstartKeepsThePreviousOutputOrWritesAWholeOne) {
  const fs::path out = testing::make_temp_dir("write-fault-quickstart") / "qs";
  walk_folder_command(
      "quickstart --config " +
          shell_quote((testing::source_dir() / "configs/quickstart.json").string()) +
          " --count 40 --epochs 1 --max-train-pairs 20 --no-paper-split --out " +
          shell_quote(out.string()),
      out);
}

// Train fills its folder in place, checkpoint by checkpoint; what it must never do under a
// fault is leave a checkpoint that is not whole, or one that --resume cannot finish from.
TEST(WriteFaults, TrainLeavesOnlyWholeCheckpointsAndResumesToTheSameWeights) {
  const fs::path in = inputs();
  const fs::path parent = testing::make_temp_dir("write-fault-train");
  auto args = [&](const fs::path& out, bool resume) {
    return "train --config " + shell_quote((in / "train.json").string()) +
           " --set output_dir=" + shell_quote(out.string()) + (resume ? " --resume" : "");
  };
  const fs::path ref = parent / "reference";
  auto reference = run_with_fault("0", args(ref, false));
  ASSERT_EQ(reference.exit_code, 0) << reference.output;
  const std::vector<Point> points = points_of(reference.output);
  ASSERT_GT(points.size(), 20u) << reference.output;
  // The files each kind of checkpoint folder holds in a run that never failed.
  std::map<std::string, std::set<std::string>> kinds;
  for (const auto& e : fs::directory_iterator(ref)) {
    if (e.is_directory()) kinds[site_of(e.path().filename().string())] = layout(snapshot(e));
  }
  ASSERT_TRUE(kinds.count("checkpoint-N") && kinds.count("best") && kinds.count("final"));
  const std::string final_weights = read_file(ref / "final" / "model.safetensors");
  const std::string best_weights = read_file(ref / "best" / "model.safetensors");

  for_each_fault(points, [&](long n, size_t i, const std::string& fault) {
    const fs::path out = parent / ("run-" + std::to_string(n));
    auto r = run_with_fault(fault, args(out, false));
    expect_reported(r, n, i);
    EXPECT_EQ(temporaries(parent), std::vector<std::string>{});
    if (fs::exists(out)) {
      for (const auto& e : fs::directory_iterator(out)) {
        if (!e.is_directory()) continue;
        const std::string kind = site_of(e.path().filename().string());
        ASSERT_TRUE(kinds.count(kind)) << e.path();
        const auto files = snapshot(e);
        EXPECT_EQ(layout(files), kinds[kind]) << e.path();
        expect_json_parses(files);
      }
    }
    auto resumed = testing::run_cohex(args(out, true));
    ASSERT_EQ(resumed.exit_code, 0) << resumed.output;
    EXPECT_EQ(temporaries(parent), std::vector<std::string>{});
    EXPECT_TRUE(read_file(out / "final" / "model.safetensors") == final_weights);
    EXPECT_TRUE(read_file(out / "best" / "model.safetensors") == best_weights);
    fs::remove_all(out);
  });
}

}  // namespace
}  // namespace cohex
