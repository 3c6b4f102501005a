// Every cohex command of README.md runs here as a reader types it, so that the README's
// examples are known to run exactly as written. A command is an indented line of the README
// that starts with `build/cohex` or `scripts/bootstrap.sh`, with its `\` continuations joined.
// The commands run in order, in one fresh folder laid out as a reader's checkout is: build/cohex
// (this build's binary), configs/ (the source tree's) and ../shared beside it.
//
// kExamples lists every such command exactly as the README has it, with the only changes made
// to it, each with its reason: a placeholder given a value (DIR, MODEL, ...), an optional
// `[...]` dropped, and for commands that take minutes to hours on 2 cores a scale-down written
// out (`--count 20000` -> `--count 300`, `--dry-run`, `--steps 1`). A README command that is
// not in the table fails EveryCommandIsListed, so a new example cannot go untested, and every
// edit must match the command, so an edit cannot silently stop applying.
//
// The build and install commands (cmake --install, cpack, apt install) are not cohex
// commands; tests/install_integration_test.cpp installs and runs an installed cohex.
// (This file runs the CLI like run_cohex does, so CMake builds the binary first.)

#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <regex>
#include <vector>

#include "core/file_util.h"
#include "core/json_fields.h"
#include "tests/command.h"
#include "tests/testing.h"

namespace cohex {
namespace {
namespace fs = std::filesystem;
using testing::CommandResult;
using testing::shell_quote;

struct Edit {
  std::string from;  // text of the README's command (must occur in it)
  std::string to;    // what runs instead
};

struct Example {
  std::string readme;       // the command as README.md has it, continuations joined by a space
  std::vector<Edit> edits;  // applied in order
  std::string why;          // the reason for the edits, or why the command is not run
  bool run = true;          // false: listed, not run (the reason in `why`)
  std::function<void(const CommandResult& result, const fs::path& cwd)> check;  // beyond exit 0
};

std::string fixture(const std::string& name) { return (testing::fixtures_dir() / name).string(); }

bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

// The README's examples, in the order the commands must run (later ones read earlier outputs).
std::vector<Example> examples() {
  const std::string model = fixture("deberta-v3-tiny");
  return {
      {"scripts/bootstrap.sh && build/cohex quickstart",
       {{"scripts/bootstrap.sh && ", ""},
        {"quickstart", "quickstart --count 150 --epochs 1 --max-train-pairs 200"}},
       "bootstrap built this binary; the full quickstart takes 5 min (150 triplets, one epoch, "
       "200 training pairs per data set: about 15 s)",
       true,
       [](const CommandResult& r, const fs::path& cwd) {
         EXPECT_TRUE(contains(r.output, "# cohex quickstart")) << r.output;
         EXPECT_TRUE(contains(r.output, "Table IV: task types unseen in training")) << r.output;
         EXPECT_TRUE(fs::is_regular_file(cwd / "experiments" / "quickstart" / "quickstart.md"));
       }},
      {"scripts/bootstrap.sh && build/cohex split --rf "
       "../shared/coexp/RoboFail_generated_w_SRL.json --cf "
       "../shared/coexp/CounterFactual_generated.json --out splits/",
       {{"scripts/bootstrap.sh && ", ""}},
       "bootstrap built this binary",
       true,
       [](const CommandResult&, const fs::path& cwd) {
         for (const char* name : {"train.csv", "val.csv", "test.csv"}) {
           EXPECT_EQ(read_file(cwd / "splits" / name),
                     read_file(testing::coexp_dir() / "preprocessed" / name))
               << name << " is not byte-identical to the authors' file";
         }
       }},
      {"scripts/bootstrap.sh && ctest --test-dir build -j \"$(nproc)\" --output-on-failure",
       {},
       "not run: it is the command that runs this test",
       false,
       nullptr},
      {"build/cohex datagen --config configs/datagen/paper-cf.json --episodes --count 20 --out "
       "episodes.json",
       {},
       "",
       true,
       nullptr},
      {"build/cohex explain --episode episodes.json --index 3 --model DIR --out explained/",
       {{"DIR", shell_quote(model)}},
       "DIR: the tiny DeBERTa-v3 fixture (its labels are NLI names)",
       true,
       [](const CommandResult&, const fs::path& cwd) {
         EXPECT_TRUE(fs::is_regular_file(cwd / "explained" / "explanation.json"));
         EXPECT_TRUE(fs::is_regular_file(cwd / "explained" / "explanation.html"));
       }},
      {"build/cohex report experiments/quickstart --out report.html [--svg-dir charts] [--csv "
       "numbers]",
       {{" [--svg-dir charts] [--csv numbers]", " --svg-dir charts --csv numbers"}},
       "the optional parts are run too (brackets dropped); the quickstart above wrote "
       "experiments/quickstart",
       true,
       [](const CommandResult&, const fs::path& cwd) {
         EXPECT_TRUE(contains(read_file(cwd / "report.html"), "<html")) << "report.html";
         EXPECT_FALSE(fs::is_empty(cwd / "charts"));
         EXPECT_FALSE(fs::is_empty(cwd / "numbers"));
       }},
      {"build/cohex data stats configs/datagen/paper-cf-scale.json",
       {},
       "",
       true,
       [](const CommandResult& r, const fs::path&) {
         EXPECT_TRUE(contains(r.output, "wrong_order_c")) << r.output;
       }},
      {"build/cohex datagen --config configs/datagen/paper-cf-scale.json --out "
       "paper-cf-100k.jsonl",
       {{"--out", "--count 2000 --out"}},
       "2000 triplets instead of 100 000 (15 s on 2 cores)",
       true,
       nullptr},
      {"build/cohex datagen --config configs/datagen/paper-cf.json --count 6200 --out /tmp/cf.json",
       {{"--out /tmp/cf.json", "--out cf.json 2>&1; test $? -eq 2 && test ! -e cf.json"}},
       "the README shows a refusal: exit 2 and no file are the expected outcome",
       true,
       [](const CommandResult& r, const fs::path&) {
         EXPECT_TRUE(contains(r.output, "672 distinct plan pairs exist")) << r.output;
         EXPECT_TRUE(contains(r.output, "at most 3364 fit")) << r.output;
       }},
      {"build/cohex datagen --config configs/datagen/all-tasks-scale.json --shard 0/2 --workers 2 "
       "--out all-1m.part0.jsonl",
       {{"--shard", "--count 2000 --shard"}},
       "2000 triplets instead of a million",
       true,
       nullptr},
      {"build/cohex split --rf coexp:RoboFail_generated_w_SRL.json --cf "
       "coexp:CounterFactual_generated.json --seed 7 --unseen-task-types \"water plant,cook "
       "egg,switch devices\" --out split7",
       {},
       "",
       true,
       nullptr},
      {"build/cohex eval --data split7/test.csv --model MODEL --out eval7   # Table IV: those "
       "three",
       {{"MODEL", shell_quote(model)}},
       "MODEL: the tiny DeBERTa-v3 fixture",
       true,
       [](const CommandResult&, const fs::path& cwd) {
         const std::string report = read_file(cwd / "eval7" / "report.md");
         EXPECT_TRUE(contains(report, "water plant")) << report;
         EXPECT_TRUE(contains(report, "cook egg")) << report;
       }},
      {"build/cohex experiment configs/paper/all.json [--seeds 0,1,2]",
       {{" [--seeds 0,1,2]", ""}, {"all.json", "all.json --dry-run"}},
       "optional part dropped; the hub checkpoints it fine-tunes cannot be downloaded here, so "
       "the dry run checks the config and lists each system with the folder to download",
       true,
       [](const CommandResult& r, const fs::path&) {
         EXPECT_TRUE(contains(r.output, "microsoft/deberta-v3-base")) << r.output;
       }},
      {"build/cohex recipe configs/offline/recipe.json",
       {{"recipe.json", "recipe.json --dry-run"}},
       "the recipe takes about 80 minutes; the dry run checks every input and stage config",
       true,
       [](const CommandResult& r, const fs::path&) {
         EXPECT_TRUE(contains(r.output, "dry run")) << r.output;
         EXPECT_TRUE(contains(r.output, "coherence")) << r.output;
       }},
      {"build/cohex datagen --config "
       "configs/ablations/generator-fidelity/seen-plus-new-authors-80.json --count 20000 --seed "
       "101 --out experiments/offline/data/generated.json",
       {{"--count 20000", "--count 300"}},
       "300 triplets instead of 20,000, so that the pre-training below takes seconds",
       true,
       nullptr},
      {"build/cohex vocab --input coexp:preprocessed/train.csv --input "
       "experiments/offline/data/generated.json --vocab-size 1000 --architecture "
       "configs/models/deberta-v3-quickstart.json --out experiments/offline/runs/vocab",
       {},
       "",
       true,
       nullptr},
      {"build/cohex pretrain --config configs/offline/pretrain-mlm.json",
       {},
       "",
       true,
       [](const CommandResult&, const fs::path& cwd) {
         EXPECT_TRUE(fs::is_regular_file(cwd / "experiments/offline/runs/pretrain-mlm/final" /
                                         "config.json"));
       }},
      {"build/cohex train --config configs/offline/finetune.json",
       {{"finetune.json", "finetune.json --set train.epochs=1"}},
       "one epoch of the ten",
       true,
       [](const CommandResult&, const fs::path& cwd) {
         EXPECT_TRUE(
             fs::is_regular_file(cwd / "experiments/offline/runs/finetune/best/config.json"));
       }},
      {"build/cohex export --checkpoint experiments/offline/runs/finetune --out exported --format "
       "both",
       {},
       "",
       true,
       [](const CommandResult&, const fs::path& cwd) {
         EXPECT_TRUE(fs::is_regular_file(cwd / "exported" / "pytorch_model.bin"));
         EXPECT_TRUE(fs::is_regular_file(cwd / "exported" / "model.safetensors"));
       }},
      {"build/cohex recipe configs/offline/recipe.json [--seeds 0,1,2] [--out DIR]",
       {{" [--seeds 0,1,2] [--out DIR]", " --seeds 0,1,2 --out recipe-run --dry-run"}},
       "DIR: recipe-run; a dry run (the recipe takes about 7 minutes)",
       true,
       [](const CommandResult& r, const fs::path&) {
         EXPECT_TRUE(contains(r.output, "recipe-run")) << r.output;
       }},
      {"build/cohex recipe configs/offline/recipe.json --init PRETRAINED_DIR --split-dir "
       "OTHER_SPLIT",
       {{"PRETRAINED_DIR", "experiments/offline/runs/pretrain-mlm/final"},
        {"OTHER_SPLIT", "splits --dry-run"}},
       "the encoder pre-trained above and the split rebuilt above; a dry run (three seeds of "
       "fine-tuning take minutes)",
       true,
       [](const CommandResult& r, const fs::path&) {
         EXPECT_TRUE(contains(r.output, "the stages before are not run")) << r.output;
       }},
      {"build/cohex recipe configs/offline/recipe.json --dry-run   # check every input, list the "
       "stages",
       {},
       "",
       true,
       nullptr},
      {"build/cohex bench --arch deberta-v3-base --batch 8 --seq 128 --mode both --json",
       {{"deberta-v3-base", "tiny"}, {"--json", "--json --steps 1"}},
       "the tiny preset, one timed step: a base training step takes 40 s here (the base preset "
       "runs in the next command)",
       true,
       [](const CommandResult& r, const fs::path&) {
         const std::string json = r.output.substr(r.output.find('{'));
         EXPECT_TRUE(parse_json(json, "bench --json").contains("train_step_s")) << r.output;
       }},
      {"build/cohex bench --arch deberta-v3-base --bf16          # matmuls in bfloat16",
       {{"--bf16", "--bf16 --steps 1 --mode infer"}},
       "one timed inference step: bfloat16 is emulated on this CPU, a training step takes minutes",
       true,
       nullptr},
      {"build/cohex bench --arch deberta-v3-base --tokenizer path/to/deberta-v3-base --data "
       "coexp:preprocessed/train.csv --infer-data coexp:preprocessed/test.csv",
       {{"deberta-v3-base --tokenizer", "tiny --tokenizer"},
        {"path/to/deberta-v3-base", shell_quote(model)},
        {"test.csv", "test.csv --max-length 64"}},
       "path/to/...: the tiny fixture's tokenizer; the tiny preset instead of the base "
       "architecture, whose epochs over the paper's 1022 pairs take an hour here, and pairs cut "
       "to 64 tokens (global padding to 256 takes 35 s even with the tiny preset)",
       true,
       nullptr},
  };
}

// The README's commands: indented lines starting with a cohex command, `\` continuations
// joined by one space.
std::vector<std::string> readme_commands() {
  const std::vector<std::string> lines =
      split_lines(read_file(testing::source_dir() / "README.md"));
  std::vector<std::string> commands;
  for (size_t i = 0; i < lines.size(); ++i) {
    const std::string& l = lines[i];
    if (l.rfind("    build/cohex ", 0) != 0 && l.rfind("    scripts/bootstrap.sh", 0) != 0)
      continue;
    std::string command = l.substr(4);
    while (!command.empty() && command.back() == '\\' && i + 1 < lines.size()) {
      command.pop_back();
      while (!command.empty() && command.back() == ' ') command.pop_back();
      const std::string& next = lines[++i];
      command += " " + next.substr(next.find_first_not_of(' '));
    }
    commands.push_back(command);
  }
  return commands;
}

TEST(ReadmeExamples, EveryCommandIsListed) {
  const std::vector<std::string> commands = readme_commands();
  ASSERT_GE(commands.size(), 15u) << "the README's command lines were not found";
  std::vector<std::string> listed;
  for (const Example& e : examples()) listed.push_back(e.readme);
  for (const std::string& c : commands) {
    EXPECT_NE(std::find(listed.begin(), listed.end(), c), listed.end())
        << "README command not in this test's kExamples (add it, run or with its reason):\n"
        << c;
  }
  for (const std::string& l : listed) {
    EXPECT_NE(std::find(commands.begin(), commands.end(), l), commands.end())
        << "listed here but no longer in the README:\n"
        << l;
  }
}

TEST(ReadmeExamples, EveryCommandRunsAsWritten) {
  const fs::path root = testing::make_temp_dir("readme-examples");
  const fs::path cwd = root / "checkout";
  fs::create_directories(cwd / "build");
  fs::create_symlink(COHEX_BINARY, cwd / "build" / "cohex");
  fs::create_symlink(testing::source_dir() / "configs", cwd / "configs");
  // ../shared as beside a checkout; the coexp data through it (COHEX_COEXP_DIR unset).
  fs::create_symlink(fs::absolute(testing::coexp_dir().parent_path()), root / "shared");
  for (const Example& e : examples()) {
    SCOPED_TRACE(e.readme);
    if (!e.run) {
      EXPECT_FALSE(e.why.empty());
      continue;
    }
    std::string command = e.readme;
    for (const Edit& edit : e.edits) {
      const size_t at = command.find(edit.from);
      ASSERT_NE(at, std::string::npos) << "edit \"" << edit.from << "\" no longer applies";
      command.replace(at, edit.from.size(), edit.to);
    }
    const auto start = std::chrono::steady_clock::now();
    const CommandResult r = testing::run_command("cd " + shell_quote(cwd.string()) +
                                                 " && env -u COHEX_COEXP_DIR " + command);
    // Each command's wall time, so that a slow example is seen in the test log.
    std::printf("[%6.1f s] %s\n",
                std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(),
                command.c_str());
    ASSERT_EQ(r.exit_code, 0) << command << "\n" << r.output;
    if (e.check) e.check(r, cwd);
  }
}

}  // namespace
}  // namespace cohex
