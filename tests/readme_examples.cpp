// The table of README.md's and docs/*.md's shell examples (tests/readme_examples.h).

#include "tests/readme_examples.h"

#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <filesystem>
#include <string>
#include <vector>

#include "core/file_util.h"
#include "core/json_fields.h"
#include "tests/command.h"
#include "tests/testing.h"

namespace cohex::readme_examples {
namespace {
namespace fs = std::filesystem;
using testing::CommandResult;
using testing::shell_quote;

std::string fixture(const std::string& name) { return (testing::fixtures_dir() / name).string(); }

bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

Check has_file(const std::string& path) {
  return [path](const CommandResult&, const fs::path& cwd) {
    EXPECT_TRUE(fs::is_regular_file(cwd / path)) << path;
  };
}

Check prints(const std::string& part) {
  return [part](const CommandResult& r, const fs::path&) {
    EXPECT_TRUE(contains(r.output, part)) << r.output;
  };
}

const char kReadme[] = "README.md";
const char kFormats[] = "docs/data-and-formats.md";
const char kStart[] = "docs/getting-started.md";
const char kGenerator[] = "docs/generator.md";
const char kTraining[] = "docs/training.md";
const char kNotCohex[] = "not run: not a cohex command (the build, the tests, the network)";
const char kOnnxExample[] =
    "not run here: OnnxExport.DocsNodeExampleRuns (tests/onnx_integration_test.cpp) runs this "
    "block as written, with the bootstrap's onnxruntime-node in place of the npm install";

const char kPythonExample[] =
    "not run here: this folder has no build/python; the pytest suite (python/tests, CTest "
    "label python) imports the built package and Python.test_package runs this example script";
const char kServeOps[] = "docs/serve-operations.md";
const char kServeReplicas[] =
    "not run: servers and nginx that run until stopped; ServeLoad.QuickFaultsOnLoopback "
    "(serve/serve_load_integration_test.cpp) runs two replicas behind nginx from "
    "scripts/serve_nginx.conf.in";

// A TCP port free on loopback now (bound and released), for docs/serve.md's server: its
// 8080 may be taken on a machine that runs tests in parallel.
int free_loopback_port() {
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  socklen_t len = sizeof addr;
  int port = 8080;
  if (fd >= 0 && bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) == 0 &&
      getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &len) == 0) {
    port = ntohs(addr.sin_port);
  }
  if (fd >= 0) close(fd);
  return port;
}

// docs/serve.md's commands: a server in the background, curl against it, then its drain.
std::vector<Example> serve_examples() {
  static const std::string port = std::to_string(free_loopback_port());
  const char kServe[] = "docs/serve.md";
  const std::string url = "127.0.0.1:8080";
  const std::string here = "127.0.0.1:" + port;
  const std::string why_port = "a port free here instead of 8080 (tests run in parallel)";
  auto curl = [&](const std::string& command, Check check) {
    return Example{{kServe}, command, {{url, here}}, why_port, true, std::move(check)};
  };
  return {
      {{kServe},
       "build/cohex serve --model experiments/quickstart/generated/train/best --port 8080 &",
       {{"build/cohex serve", "sh -c 'timeout 600 build/cohex serve"},
        {"--port 8080 &", "--port " + port + " > serve.log 2>&1 & echo $! > serve.pid'"}},
       "in `sh -c`, with its output to a file and its pid kept, since each command runs in a "
       "shell of its own behind `env` (and at most 10 minutes); " +
           why_port,
       true,
       nullptr},
      {{kServe},
       "until curl -sf http://127.0.0.1:8080/readyz; do sleep 0.5; done",
       {{"until", "sh -c 'until"}, {url, here}, {"done", "done'"}},
       "in `sh -c`, since each command runs behind `env`, which takes a program, not a shell "
       "loop; " +
           why_port,
       true,
       prints("ready")},
      curl("curl -s -H 'Content-Type: application/json' -d '{\"pairs\": [{\"premise\": \"The robot "
           "picked up the pot. The robot put the pot on the stove burner.\", \"hypothesis\": "
           "\"The robot failed to pick up the pot.\"}, {\"premise\": \"The robot moved to the "
           "fridge.\", \"hypothesis\": \"The egg fell.\"}]}' http://127.0.0.1:8080/v1/classify",
           [](const CommandResult& r, const fs::path&) {
             const Json j = parse_json(r.output, "classify");
             EXPECT_EQ(j.at("results").size(), 2u) << r.output;
             EXPECT_TRUE(j["results"][0].contains("probs")) << r.output;
           }),
      {{kServe},
       "build/cohex datagen --config configs/datagen/paper-cf.json --episodes --count 1 --out "
       "episode.json",
       {},
       "",
       true,
       has_file("episode.json")},
      curl("curl -s -H 'Content-Type: application/json' --data-binary @episode.json "
           "http://127.0.0.1:8080/v1/explain > explanation.json",
           [](const CommandResult&, const fs::path& cwd) {
             EXPECT_TRUE(read_json_file((cwd / "explanation.json").string()).contains("refined"));
           }),
      curl("curl -s -H 'Content-Type: application/json' --data-binary @episode.json "
           "'http://127.0.0.1:8080/v1/explain?format=svg' > explanation.svg",
           [](const CommandResult&, const fs::path& cwd) {
             EXPECT_TRUE(contains(read_file(cwd / "explanation.svg"), "<svg"));
           }),
      curl("curl -s http://127.0.0.1:8080/v1/model", prints("\"fingerprint\"")),
      curl("curl -s http://127.0.0.1:8080/healthz", prints("ok")),
      curl("curl -s http://127.0.0.1:8080/metrics", prints("cohex_http_requests_total")),
      curl("curl -s http://127.0.0.1:8080/openapi.json > openapi.json", has_file("openapi.json")),
      curl("curl -s -X POST -d '' http://127.0.0.1:8080/v1/admin/reload", prints("reloaded")),
      {{kServe},
       "kill -TERM %1                    # drain: answer what was accepted, exit 0",
       {{"%1",
         "$(cat serve.pid) && while kill -0 $(cat serve.pid) 2>/dev/null; do sleep 0.1; done"}},
       "the pid kept by the first command (each command runs in a shell of its own), and wait "
       "for the exit",
       true,
       [](const CommandResult&, const fs::path& cwd) {
         EXPECT_TRUE(contains(read_file(cwd / "serve.log"), "cohex serve: stopped"))
             << read_file(cwd / "serve.log");
       }},
  };
}

}  // namespace

std::vector<Example> examples() {
  const std::string model = shell_quote(fixture("deberta-v3-tiny"));
  const std::string quickstart_scaled = "quickstart --count 150 --epochs 1 --max-train-pairs 200";
  std::vector<Example> list = {
      {{kReadme, kStart},
       "scripts/bootstrap.sh && build/cohex quickstart",
       {{"scripts/bootstrap.sh && ", ""}, {"quickstart", quickstart_scaled}},
       "bootstrap built this binary; the full quickstart takes 5 min (150 triplets, one epoch, "
       "200 training pairs per data set: about 15 s)",
       true,
       [](const CommandResult& r, const fs::path& cwd) {
         EXPECT_TRUE(contains(r.output, "# cohex quickstart")) << r.output;
         EXPECT_TRUE(contains(r.output, "Table IV: task types unseen in training")) << r.output;
         EXPECT_TRUE(fs::is_regular_file(cwd / "experiments" / "quickstart" / "quickstart.md"));
       }},
      {{kReadme, kStart},
       "scripts/bootstrap.sh && ctest --test-dir build -j \"$(nproc)\" --output-on-failure",
       {},
       "not run: it is the command that runs this test",
       false,
       nullptr},
      {{kStart},
       "scripts/bootstrap.sh",
       {},
       "not run: bootstrap built this binary",
       false,
       nullptr},
      {{kStart},
       "cmake --install build --prefix ~/.local        # bin/cohex, lib/cohex/libcohex_spm.so, "
       "share/cohex/configs/",
       {},
       "not run: tests/install_integration_test.cpp installs into a temporary prefix",
       false,
       nullptr},
      {{kStart},
       "(cd build && cpack -G DEB)                     # cohex_0.1.0_amd64.deb",
       {},
       kNotCohex,
       false,
       nullptr},
      {{kStart},
       "sudo apt install ./build/cohex_0.1.0_amd64.deb # or dpkg -i, on a machine with Debian's "
       "libtorch1.13",
       {},
       kNotCohex,
       false,
       nullptr},
      {{kStart},
       "data/fetch.sh",
       {},
       "not run: it downloads (the data is in ../shared here)",
       false,
       nullptr},
      {{kStart},
       "scripts/bootstrap.sh && build/cohex split --rf "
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
      {{kReadme, kFormats},
       "build/cohex datagen --config configs/datagen/paper-cf.json --episodes --count 2 --out "
       "two-episodes.json",
       {},
       "",
       true,
       has_file("two-episodes.json")},
      {{"docs/explain.md"},
       "build/cohex datagen --config configs/datagen/paper-cf.json --episodes --count 20 --out "
       "episodes.json",
       {},
       "",
       true,
       nullptr},
      {{"docs/explain.md"},
       "build/cohex explain --episode episodes.json --index 3 --model DIR --out explained/",
       {{"DIR", model}},
       "DIR: the tiny DeBERTa-v3 fixture (its labels are NLI names)",
       true,
       [](const CommandResult&, const fs::path& cwd) {
         EXPECT_TRUE(fs::is_regular_file(cwd / "explained" / "explanation.json"));
         EXPECT_TRUE(fs::is_regular_file(cwd / "explained" / "explanation.html"));
       }},
      {{kReadme},
       "build/cohex explain --episode two-episodes.json --index 1 --model "
       "experiments/quickstart/generated/train/best --out explained-quickstart",
       {},
       "the quickstart above trained the model",
       true,
       has_file("explained-quickstart/explanation.json")},
      {{"docs/report.md"},
       "build/cohex report experiments/quickstart --out report.html [--svg-dir charts] [--csv "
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
      {{kReadme},
       "build/cohex report experiments/quickstart --out quickstart-report.html",
       {},
       "",
       true,
       has_file("quickstart-report.html")},
      {{kReadme, "docs/export.md"},
       "build/cohex export --checkpoint experiments/quickstart/generated/train --out exported "
       "--format both",
       {},
       "the quickstart above trained the model",
       true,
       [](const CommandResult&, const fs::path& cwd) {
         EXPECT_TRUE(fs::is_regular_file(cwd / "exported" / "pytorch_model.bin"));
         EXPECT_TRUE(fs::is_regular_file(cwd / "exported" / "model.safetensors"));
       }},
      {{kReadme},
       "build/cohex datagen --config configs/datagen/paper-cf.json --count 620 --out cf-620.json",
       {},
       "",
       true,
       has_file("cf-620.json")},
      {{kGenerator},
       "build/cohex data stats configs/datagen/paper-cf-scale.json",
       {},
       "",
       true,
       prints("wrong_order_c")},
      {{kGenerator},
       "build/cohex datagen --config configs/datagen/paper-cf-scale.json --out "
       "paper-cf-100k.jsonl",
       {{"--out", "--count 2000 --out"}},
       "2000 triplets instead of 100 000 (15 s on 2 cores)",
       true,
       nullptr},
      {{kGenerator},
       "build/cohex datagen --config configs/datagen/paper-cf.json --count 6200 --out /tmp/cf.json",
       {{"--out /tmp/cf.json", "--out cf.json 2>&1; test $? -eq 2 && test ! -e cf.json"}},
       "the page shows a refusal: exit 2 and no file are the expected outcome",
       true,
       [](const CommandResult& r, const fs::path&) {
         EXPECT_TRUE(contains(r.output, "672 distinct plan pairs exist")) << r.output;
         EXPECT_TRUE(contains(r.output, "at most 3364 fit")) << r.output;
       }},
      {{kGenerator},
       "build/cohex datagen --config configs/datagen/all-tasks-scale.json --shard 0/2 --workers 2 "
       "--out all-1m.part0.jsonl",
       {{"--shard", "--count 2000 --shard"}},
       "2000 triplets instead of a million",
       true,
       nullptr},
      {{"docs/tasks.md"},
       "build/cohex data stats configs/datagen/new-tasks.json",
       {},
       "",
       true,
       nullptr},
      {{"docs/tasks.md"},
       "build/cohex datagen --config configs/datagen/new-tasks.json --count 200 --out "
       "new-tasks.json",
       {},
       "",
       true,
       has_file("new-tasks.json")},
      {{"docs/tasks.md"},
       "build/cohex rules --data new-tasks.json --out new-tasks-rules.jsonl",
       {},
       "",
       true,
       has_file("new-tasks-rules.jsonl")},
      {{kFormats},
       "build/cohex split --rf coexp:RoboFail_generated_w_SRL.json --cf "
       "coexp:CounterFactual_generated.json --seed 7 --unseen-task-types \"water plant,cook "
       "egg,switch devices\" --out split7",
       {},
       "",
       true,
       nullptr},
      {{kFormats},
       "build/cohex eval --data split7/test.csv --model MODEL --out eval7   # Table IV: those "
       "three",
       {{"MODEL", model}},
       "MODEL: the tiny DeBERTa-v3 fixture",
       true,
       [](const CommandResult&, const fs::path& cwd) {
         const std::string report = read_file(cwd / "eval7" / "report.md");
         EXPECT_TRUE(contains(report, "water plant")) << report;
         EXPECT_TRUE(contains(report, "cook egg")) << report;
       }},
      {{kReadme},
       "build/cohex experiment configs/paper/all.json --seeds 0,1,2",
       {{"all.json", "all.json --dry-run"}},
       "the hub checkpoints it fine-tunes cannot be downloaded here, so the dry run checks the "
       "config and lists each system with the folder to download",
       true,
       prints("microsoft/deberta-v3-base")},
      {{"docs/reproducing.md"},
       "build/cohex experiment configs/paper/all.json [--seeds 0,1,2]",
       {{" [--seeds 0,1,2]", ""}, {"all.json", "all.json --dry-run"}},
       "optional part dropped; a dry run, as above",
       true,
       prints("microsoft/deberta-v3-base")},
      {{"docs/experiments.md"},
       "build/cohex experiment configs/paper/all.json --dry-run   # check the config, list each "
       "system",
       {{"   # check the config, list each system", ""}},
       "the comment dropped, so that the listing on stderr is captured too",
       true,
       prints("microsoft/deberta-v3-base")},
      {{kReadme, "docs/experiments.md"},
       "build/cohex experiment configs/ablations/generator-fidelity/ablation.json --jobs 2",
       {{"--jobs 2", "--jobs 2 --dry-run"}},
       "the ablation trains for 41 minutes; the dry run checks the config and its generator "
       "configs",
       true,
       nullptr},
      {{"docs/experiments.md"},
       "experiments/run_offline_ablations.sh               # all seven, cheapest first; or name "
       "some",
       {},
       "not run: seven ablations of three seeds each train for hours",
       false,
       nullptr},
      {{kReadme, "docs/reproducing.md"},
       "build/cohex recipe configs/offline/recipe.json",
       {{"recipe.json", "recipe.json --dry-run"}},
       "the recipe takes about 30 minutes; the dry run checks every input and stage config",
       true,
       [](const CommandResult& r, const fs::path&) {
         EXPECT_TRUE(contains(r.output, "dry run")) << r.output;
         EXPECT_TRUE(contains(r.output, "coherence")) << r.output;
       }},
      {{kTraining},
       "build/cohex datagen --config "
       "configs/ablations/generator-fidelity/seen-plus-new-authors-80.json --count 20000 --seed "
       "101 --out experiments/offline/data/generated.json",
       {{"--count 20000", "--count 300"}},
       "300 triplets instead of 20,000, so that the pre-training below takes seconds",
       true,
       nullptr},
      {{kTraining},
       "build/cohex vocab --input coexp:preprocessed/train.csv --input "
       "experiments/offline/data/generated.json --vocab-size 1000 --architecture "
       "configs/models/deberta-v3-quickstart.json --out experiments/offline/runs/vocab",
       {},
       "",
       true,
       nullptr},
      {{kTraining},
       "build/cohex pretrain --config configs/offline/pretrain-mlm.json",
       {{"pretrain-mlm.json", "pretrain-mlm.json --set model.max_length=64"}},
       "texts cut to 64 tokens of the 256: the same steps in half the time",
       true,
       has_file("experiments/offline/runs/pretrain-mlm/final/config.json")},
      {{kTraining},
       "build/cohex train --config configs/offline/finetune.json",
       {{"finetune.json", "finetune.json --set train.epochs=1 --set model.max_length=64"}},
       "one epoch of the ten, pairs cut to 64 tokens of the 256",
       true,
       has_file("experiments/offline/runs/finetune/best/config.json")},
      {{kReadme},
       "build/cohex launch --nproc 2 -- train --config configs/offline/finetune.json --set "
       "output_dir=experiments/offline/runs/finetune-2ranks",
       {{"finetune.json", "finetune.json --set train.epochs=1 --set model.max_length=64"}},
       "one epoch of the ten, pairs cut to 64 tokens of the 256, on two ranks; the pre-training "
       "above wrote its init",
       true,
       has_file("experiments/offline/runs/finetune-2ranks/best/config.json")},
      {{kTraining},
       "MASTER_ADDR=10.0.0.1 MASTER_PORT=29500 WORLD_SIZE=2 RANK=0 build/cohex train --config FILE",
       {},
       "not run: it needs a second host",
       false,
       nullptr},
      {{kTraining},
       "MASTER_ADDR=10.0.0.1 MASTER_PORT=29500 WORLD_SIZE=2 RANK=1 build/cohex train --config FILE",
       {},
       "not run: it needs a second host",
       false,
       nullptr},
      {{kTraining},
       "build/cohex recipe configs/offline/recipe.json [--seeds 0,1,2] [--out DIR]",
       {{" [--seeds 0,1,2] [--out DIR]", " --seeds 0,1,2 --out recipe-run --dry-run"}},
       "DIR: recipe-run; a dry run (the recipe takes about 30 minutes)",
       true,
       prints("recipe-run")},
      {{kTraining},
       "build/cohex recipe configs/offline/recipe.json --init PRETRAINED_DIR --split-dir "
       "OTHER_SPLIT",
       {{"PRETRAINED_DIR", "experiments/offline/runs/pretrain-mlm/final"},
        {"OTHER_SPLIT", "splits --dry-run"}},
       "the encoder pre-trained above and the split rebuilt above; a dry run (three seeds of "
       "fine-tuning take minutes)",
       true,
       prints("the stages before are not run")},
      {{kTraining},
       "build/cohex recipe configs/offline/recipe.json --dry-run   # check every input, list the "
       "stages",
       {},
       "",
       true,
       nullptr},
      {{"docs/performance.md"},
       "build/cohex bench --arch deberta-v3-base --batch 8 --seq 128 --mode both --json",
       {{"deberta-v3-base", "tiny"}, {"--json", "--json --steps 1"}},
       "the tiny preset, one timed step: a base training step takes 40 s here (the base preset "
       "runs in the next command)",
       true,
       [](const CommandResult& r, const fs::path&) {
         const std::string json = r.output.substr(r.output.find('{'));
         EXPECT_TRUE(parse_json(json, "bench --json").contains("train_step_s")) << r.output;
       }},
      {{"docs/performance.md"},
       "build/cohex bench --arch deberta-v3-base --bf16          # matmuls in bfloat16",
       {{"--bf16", "--bf16 --steps 1 --mode infer"}},
       "one timed inference step: bfloat16 is emulated on this CPU, a training step takes minutes",
       true,
       nullptr},
      {{"docs/performance.md"},
       "build/cohex bench --arch deberta-v3-base --tokenizer path/to/deberta-v3-base --data "
       "coexp:preprocessed/train.csv --infer-data coexp:preprocessed/test.csv",
       {{"deberta-v3-base --tokenizer", "tiny --tokenizer"},
        {"path/to/deberta-v3-base", model},
        {"test.csv", "test.csv --max-length 64"}},
       "path/to/...: the tiny fixture's tokenizer; the tiny preset instead of the base "
       "architecture, whose epochs over the paper's 1022 pairs take an hour here, and pairs cut "
       "to 64 tokens (global padding to 256 takes 35 s even with the tiny preset)",
       true,
       nullptr},
      {{"docs/performance.md"},
       "build/cohex bench --arch deberta-v3-base --mode infer --quantize int8",
       {{"--quantize int8", "--quantize int8 --steps 1"}},
       "one timed inference step",
       true,
       prints("int8 dynamic")},
      {{"docs/reliability.md"},
       "scripts/fuzz.sh safetensors 1800    # one target, up to 30 minutes",
       {},
       "not run: a sanitizer build and 30 minutes; ctest replays the corpus (fuzz_replay.*)",
       false,
       nullptr},
      {{"docs/reliability.md"},
       "scripts/fuzz.sh all 300             # every target, up to 5 minutes each",
       {},
       "not run: a sanitizer build and over an hour; ctest replays the corpus",
       false,
       nullptr},
      {{"docs/reliability.md"},
       "COHEX_FAULT_INJECT=0 build/cohex eval ...          # lists every operation on stderr, "
       "fails none",
       {},
       "not run: `...` stands for any command; tests/write_fault_integration_test.cpp walks "
       "the faults of eval, export, quickstart and train",
       false,
       nullptr},
      {{"docs/reliability.md"},
       "COHEX_FAULT_INJECT=17:EIO build/cohex eval ...     # operation 17 fails with EIO (default "
       "ENOSPC)",
       {},
       "not run: as above",
       false,
       nullptr},
      {{"docs/development.md"},
       "cmake --build build -j \"$(nproc)\"            # or --target cohex",
       {},
       kNotCohex,
       false,
       nullptr},
      {{"docs/development.md"},
       "ctest --test-dir build -j \"$(nproc)\" --output-on-failure   # everything: what CI runs "
       "after bootstrap",
       {},
       "not run: it runs this test",
       false,
       nullptr},
      {{"docs/development.md"},
       "ctest --test-dir build -L unit                             # one label",
       {},
       kNotCohex,
       false,
       nullptr},
      {{"docs/development.md"},
       "ctest --test-dir build -R 'ReadmeExamples|CliReference' --output-on-failure",
       {},
       "not run: it runs this test",
       false,
       nullptr},
      {{"docs/cli.md"},
       "scripts/cli_reference.sh",
       {},
       "not run here: tests/cli_reference_integration_test.cpp runs it",
       false,
       nullptr},
      {{"docs/export-onnx.md"},
       "build/cohex export --checkpoint ../shared/fixtures/hf-tiny/deberta-v3-tiny --out "
       "model-onnx --format onnx",
       {},
       kOnnxExample,
       false,
       nullptr},
      {{"docs/export-onnx.md"},
       "echo '{\"premise\": \"Robot attempts to pick up pot. Robot sees pot on stove.\", "
       "\"hypothesis\": \"The robot dropped the pot.\"}' > pairs.jsonl",
       {},
       kOnnxExample,
       false,
       nullptr},
      {{"docs/export-onnx.md"},
       "build/cohex tokenize --model model-onnx --data pairs.jsonl > tokens.jsonl",
       {},
       kOnnxExample,
       false,
       nullptr},
      {{"docs/export-onnx.md"},
       "npm install onnxruntime-node@1.30.0 --ignore-scripts",
       {},
       kOnnxExample,
       false,
       nullptr},
      {{"docs/export-onnx.md"},
       "node predict.js model-onnx tokens.jsonl",
       {},
       kOnnxExample,
       false,
       nullptr},
      {{kReadme, "docs/python.md"},
       "PYTHONPATH=build/python /usr/bin/python3 -c \"import cohex; print(cohex.__version__)\"",
       {},
       kPythonExample,
       false,
       nullptr},
      {{"docs/python.md"},
       "PYTHONPATH=build/python /usr/bin/python3 examples/python/reproduce_table_iv.py",
       {},
       kPythonExample,
       false,
       nullptr},
      {{"docs/python.md"},
       "ctest --test-dir build -L python --output-on-failure",
       {},
       kNotCohex,
       false,
       nullptr},
      {{kServeOps},
       "build/cohex serve --model experiments/quickstart/generated/train/best --port 8081 &",
       {},
       kServeReplicas,
       false,
       nullptr},
      {{kServeOps},
       "build/cohex serve --model experiments/quickstart/generated/train/best --port 8082 &",
       {},
       kServeReplicas,
       false,
       nullptr},
      {{kServeOps},
       "nginx -p \"$PWD/lb\" -c \"$PWD/lb/nginx.conf\"",
       {},
       kServeReplicas,
       false,
       nullptr},
      {{kServeOps},
       "scripts/serve_load.sh --model experiments/quickstart/generated/train/best --out serve-load",
       {},
       "not run: the full-size load and fault run takes minutes; its --quick mode is "
       "ServeLoad.QuickFaultsOnLoopback (serve/serve_load_integration_test.cpp)",
       false,
       nullptr},
      {{kServeOps},
       "scripts/serve_load.sh --quick --model ../shared/fixtures/hf-tiny/deberta-v3-tiny",
       {},
       "not run here: ServeLoad.QuickFaultsOnLoopback (serve/serve_load_integration_test.cpp) "
       "runs it and asserts each stage's numbers",
       false,
       nullptr},
  };
  for (Example& e : serve_examples()) list.push_back(std::move(e));
  return list;
}

}  // namespace cohex::readme_examples
