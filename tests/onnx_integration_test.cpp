// `cohex export --format onnx` checked end to end: onnx.checker (full_check) accepts every
// export, and ONNX Runtime (onnxruntime-node, scripts/onnx_check.js) gives cohex's own logits
// within 1e-4 on the golden fixtures' inputs and on long, partly padded batches, where
// DeBERTa's log-bucketed relative positions and the masks matter. A DeBERTa model with 128
// instead of 256 position buckets fails that comparison (the negative control), and the Node.js
// example of docs/export-onnx.md runs as written.
//
// The ONNX Runtime checks skip, saying why, only where node or the onnxruntime-node package
// (scripts/bootstrap.sh installs it into build/node) is absent. (This file runs the CLI like
// run_cohex does, so CMake builds the binary first.)

#include <gtest/gtest.h>
#include <torch/torch.h>

#include <filesystem>
#include <regex>
#include <string>
#include <vector>

#include "core/file_util.h"
#include "core/json_fields.h"
#include "model/auto.h"
#include "model/onnx_export.h"
#include "tests/command.h"
#include "tests/hf_golden.h"
#include "tests/testing.h"
#include "train/model_init.h"

namespace cohex {
namespace {
namespace fs = std::filesystem;
using testing::run_command;
using testing::shell_quote;

constexpr double kTolerance = 1e-4;  // the bar: cohex's logits within 1e-4

fs::path node_modules() { return fs::path(COHEX_BUILD_DIR) / "node" / "node_modules"; }

// Why ONNX Runtime cannot run here, or "" when it can.
std::string ort_absent_reason() {
  if (run_command("command -v node").exit_code != 0) return "node is not on PATH";
  if (!fs::exists(node_modules() / "onnxruntime-node" / "package.json")) {
    return (node_modules() / "onnxruntime-node").string() + " is not installed";
  }
  return "";
}

#define SKIP_WITHOUT_ONNX_RUNTIME()                                                          \
  if (const std::string why = ort_absent_reason(); !why.empty()) {                           \
    GTEST_SKIP() << "ONNX Runtime checks skipped: " << why                                   \
                 << " (scripts/bootstrap.sh installs onnxruntime-node@1.30.0 with npm into " \
                 << node_modules().parent_path().string() << ")";                            \
  }

// onnx.checker.check_model(full_check=True) of Debian's python3-onnx (ONNX 1.12).
void expect_valid_onnx(const fs::path& file) {
  const testing::CommandResult r = run_command(
      "/usr/bin/python3 -c 'import sys, onnx; "
      "onnx.checker.check_model(onnx.load(sys.argv[1]), full_check=True)' " +
      shell_quote(file.string()));
  EXPECT_EQ(r.exit_code, 0) << file << " fails onnx.checker (python3-onnx, which "
                            << "scripts/bootstrap.sh installs):\n"
                            << r.output;
}

Json tensor_rows(const torch::Tensor& t) {
  Json rows = Json::array();
  for (int64_t i = 0; i < t.size(0); ++i) {
    Json row = Json::array();
    for (int64_t j = 0; j < t.size(1); ++j) row.push_back(t[i][j].item<int64_t>());
    rows.push_back(row);
  }
  return rows;
}

// ONNX Runtime's logits of `model_file` for each batch.
std::vector<torch::Tensor> ort_logits(const fs::path& model_file,
                                      const std::vector<model::Batch>& batches) {
  Json inputs = Json::array();
  for (const model::Batch& b : batches) {
    Json one = {{"input_ids", tensor_rows(b.input_ids)},
                {"attention_mask", tensor_rows(b.attention_mask)}};
    if (b.token_type_ids.defined()) one["token_type_ids"] = tensor_rows(b.token_type_ids);
    inputs.push_back(one);
  }
  const fs::path input_file = model_file.parent_path() / "onnx_inputs.json";
  write_file_atomic(input_file, inputs.dump());
  const testing::CommandResult r = run_command(
      "NODE_PATH=" + shell_quote(node_modules().string()) + " node " +
      shell_quote((testing::source_dir() / "scripts" / "onnx_check.js").string()) + " " +
      shell_quote(model_file.string()) + " " + shell_quote(input_file.string()) + " 2>&1");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  std::vector<torch::Tensor> out;
  if (r.exit_code != 0) return out;
  const Json parsed = Json::parse(r.output);
  for (const Json& rows : parsed.at("logits")) {
    out.push_back(testing::golden_float_tensor(rows));
  }
  return out;
}

torch::Tensor cohex_logits(model::SequenceClassifierImpl& m, const model::Batch& b) {
  torch::NoGradGuard no_grad;
  m.eval();
  return m.forward(b);
}

// The largest |ONNX Runtime − cohex| over the batches' logits.
double max_difference(model::SequenceClassifierImpl& m,
                      const fs::path& onnx_file,
                      const std::vector<model::Batch>& batches) {
  const std::vector<torch::Tensor> ort = ort_logits(onnx_file, batches);
  EXPECT_EQ(ort.size(), batches.size());
  double worst = 0;
  for (size_t i = 0; i < ort.size() && i < batches.size(); ++i) {
    const torch::Tensor mine = cohex_logits(m, batches[i]);
    EXPECT_EQ(ort[i].sizes(), mine.sizes()) << "batch " << i;
    if (ort[i].sizes() == mine.sizes())
      worst = std::max(worst, testing::max_abs_diff(ort[i], mine));
  }
  return worst;
}

// A batch of random real tokens (never `pad`), rows of `lengths` tokens padded to the longest
// with `pad`: right-padded, except that the last row, when there are three or more, is
// left-padded. Token types 0 for the first half of each row's tokens, 1 after (only with
// `types`).
model::Batch random_batch(
    const std::vector<int64_t>& lengths, int64_t vocab, int64_t pad, bool types, uint64_t seed) {
  torch::manual_seed(seed);
  const int64_t seq = *std::max_element(lengths.begin(), lengths.end());
  const auto rows = static_cast<int64_t>(lengths.size());
  torch::Tensor ids = torch::full({rows, seq}, pad, torch::kInt64);
  torch::Tensor mask = torch::zeros({rows, seq}, torch::kInt64);
  torch::Tensor type_ids = torch::zeros({rows, seq}, torch::kInt64);
  for (int64_t i = 0; i < rows; ++i) {
    const int64_t n = lengths[i];
    const int64_t start = (rows >= 3 && i + 1 == rows) ? seq - n : 0;
    torch::Tensor real = torch::randint(1, vocab - 1, {n}, torch::kInt64);
    real = torch::where(real == pad, torch::full({}, vocab - 1, torch::kInt64), real);
    ids[i].narrow(0, start, n).copy_(real);
    mask[i].narrow(0, start, n).fill_(1);
    type_ids[i].narrow(0, start + n / 2, n - n / 2).fill_(1);
  }
  model::Batch b;
  b.input_ids = ids;
  b.attention_mask = mask;
  if (types) b.token_type_ids = type_ids;
  return b;
}

// The golden fixture's inputs: its padded batch and its first cases, one per batch.
std::vector<model::Batch> golden_batches(const Json& golden, bool types) {
  std::vector<model::Batch> batches;
  const Json& padded = golden.at("padded_batch");
  model::Batch b;
  b.input_ids = testing::golden_int_tensor(padded.at("input_ids"));
  b.attention_mask = testing::golden_int_tensor(padded.at("attention_mask"));
  if (types) b.token_type_ids = testing::golden_int_tensor(padded.at("token_type_ids"));
  batches.push_back(b);
  for (size_t i = 0; i < 4 && i < golden.at("cases").size(); ++i) {
    const Json& c = golden.at("cases")[i];
    model::Batch one;
    one.input_ids = testing::golden_int_tensor(Json::array({c.at("input_ids")}));
    one.attention_mask = torch::ones_like(one.input_ids);
    if (types)
      one.token_type_ids = testing::golden_int_tensor(Json::array({c.at("token_type_ids")}));
    batches.push_back(one);
  }
  return batches;
}

class OnnxFixture : public ::testing::TestWithParam<std::string> {};

TEST_P(OnnxFixture, ExportMatchesCohexInOnnxRuntime) {
  const std::string name = GetParam();
  const fs::path fixture = testing::fixtures_dir() / name;
  const fs::path out = testing::make_temp_dir("onnx-export") / name;
  const testing::CommandResult r =
      testing::run_cohex("export --checkpoint " + shell_quote(fixture.string()) + " --out " +
                         shell_quote(out.string()) + " --format onnx");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  // The Hugging Face folder's config and tokenizer beside model.onnx, and no PyTorch weights.
  for (const char* file :
       {"model.onnx", "config.json", "tokenizer_config.json", "special_tokens_map.json"}) {
    EXPECT_TRUE(fs::is_regular_file(out / file)) << file;
  }
  EXPECT_FALSE(fs::exists(out / "model.safetensors"));
  EXPECT_FALSE(fs::exists(out / "pytorch_model.bin"));
  expect_valid_onnx(out / "model.onnx");
  SKIP_WITHOUT_ONNX_RUNTIME();

  model::SequenceClassifier m = train::load_model_folder(fixture).model;
  const bool types = m->uses_token_type_ids();
  const Json golden = Json::parse(read_file(testing::fixtures_dir() / (name + ".golden.json")));
  std::vector<model::Batch> batches = golden_batches(golden, types);
  // The longest inputs the model embeds (BERT's and RoBERTa's 256 absolute positions; 300
  // for DeBERTa-v3, whose relative positions are log-bucketed beyond 8 tokens here), in a
  // batch padded on both sides.
  const int64_t longest = m->max_input_length() > 0 ? m->max_input_length() : 300;
  const int64_t vocab = m->config().raw.at("vocab_size").get<int64_t>();
  const int64_t pad = m->config().raw.value("pad_token_id", 0);
  batches.push_back(random_batch({longest, longest - 37, longest / 2}, vocab, pad, types, 7));
  EXPECT_LE(max_difference(*m, out / "model.onnx", batches), kTolerance);
}

INSTANTIATE_TEST_SUITE_P(HfTiny,
                         OnnxFixture,
                         ::testing::Values("bert-tiny", "roberta-tiny", "deberta-v3-tiny"),
                         [](const auto& info) {
                           return std::regex_replace(info.param, std::regex("-"), "_");
                         });

TEST(OnnxExport, Fp16WeightsComputeCohexOnRoundedWeights) {
  const fs::path fixture = testing::fixtures_dir() / "deberta-v3-tiny";
  const fs::path out = testing::make_temp_dir("onnx-fp16") / "deberta-v3-tiny";
  const testing::CommandResult r =
      testing::run_cohex("export --checkpoint " + shell_quote(fixture.string()) + " --out " +
                         shell_quote(out.string()) + " --format onnx-fp16");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  expect_valid_onnx(out / "model.onnx");
  model::SequenceClassifier m = train::load_model_folder(fixture).model;
  int64_t parameters = 0;
  {
    // The graph computes in float32 on the weights rounded to float16.
    torch::NoGradGuard no_grad;
    for (auto& p : m->parameters()) {
      parameters += p.numel();
      p.copy_(p.to(torch::kFloat16).to(torch::kFloat32));
    }
  }
  // Two bytes a weight, and little else.
  EXPECT_LT(fs::file_size(out / "model.onnx"), static_cast<uintmax_t>(parameters * 2 + 200000));
  SKIP_WITHOUT_ONNX_RUNTIME();
  const Json golden =
      Json::parse(read_file(testing::fixtures_dir() / "deberta-v3-tiny.golden.json"));
  std::vector<model::Batch> batches = golden_batches(golden, false);
  batches.push_back(random_batch({300, 263, 150}, 407, 0, false, 9));
  EXPECT_LE(max_difference(*m, out / "model.onnx", batches), kTolerance);
}

// --onnx-external-data: the weights in model.onnx_data, page-aligned, the graph naming them;
// the pair passes the checker and ONNX Runtime computes cohex's logits from it. Without an
// ONNX format the flag is refused.
TEST(OnnxExport, ExternalDataHoldsTheWeightsBesideTheGraph) {
  const fs::path fixture = testing::fixtures_dir() / "deberta-v3-tiny";
  const fs::path dir = testing::make_temp_dir("onnx-external");
  const std::string args = "export --checkpoint " + shell_quote(fixture.string()) + " --out ";
  const testing::CommandResult inline_run =
      testing::run_cohex(args + shell_quote((dir / "inline").string()) + " --format onnx");
  ASSERT_EQ(inline_run.exit_code, 0) << inline_run.output;
  const fs::path out = dir / "external";
  const testing::CommandResult r =
      testing::run_cohex(args + shell_quote(out.string()) + " --format onnx --onnx-external-data");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  ASSERT_TRUE(fs::is_regular_file(out / "model.onnx_data"));
  const auto graph = fs::file_size(out / "model.onnx");
  const auto data = fs::file_size(out / "model.onnx_data");
  const auto whole = fs::file_size(dir / "inline" / "model.onnx");
  // The weights moved: the graph keeps only small constants, the data file holds the rest.
  EXPECT_LT(graph, whole / 4);
  EXPECT_GT(graph + data, whole * 9 / 10);
  EXPECT_NE(read_file(out / "model.onnx").find("model.onnx_data"), std::string::npos);
  expect_valid_onnx(out / "model.onnx");
  const testing::CommandResult refused = testing::run_cohex(
      args + shell_quote((dir / "bin").string()) + " --format bin --onnx-external-data");
  EXPECT_EQ(refused.exit_code, 2) << refused.output;
  EXPECT_NE(refused.output.find("--onnx-external-data: expected --format onnx or onnx-fp16"),
            std::string::npos)
      << refused.output;
  EXPECT_FALSE(fs::exists(dir / "bin"));
  SKIP_WITHOUT_ONNX_RUNTIME();
  model::SequenceClassifier m = train::load_model_folder(fixture).model;
  const Json golden =
      Json::parse(read_file(testing::fixtures_dir() / "deberta-v3-tiny.golden.json"));
  std::vector<model::Batch> batches = golden_batches(golden, false);
  batches.push_back(random_batch({300, 263, 150}, 407, 0, false, 11));
  EXPECT_LE(max_difference(*m, out / "model.onnx", batches), kTolerance);
}

// A DeBERTa-v3 config of width 32 with `buckets` position buckets over max_relative_positions
// 512 (DeBERTa-v3-base's 256 and 512), weights drawn with std `init_std`.
Json deberta_config(int64_t buckets, double init_std) {
  return {{"model_type", "deberta-v2"},
          {"vocab_size", 300},
          {"hidden_size", 32},
          {"num_hidden_layers", 2},
          {"num_attention_heads", 4},
          {"intermediate_size", 64},
          {"hidden_act", "gelu"},
          {"hidden_dropout_prob", 0.0},
          {"attention_probs_dropout_prob", 0.0},
          {"max_position_embeddings", 512},
          {"max_relative_positions", -1},
          {"position_buckets", buckets},
          {"relative_attention", true},
          {"pos_att_type", {"p2c", "c2p"}},
          {"share_att_key", true},
          {"norm_rel_ebd", "layer_norm"},
          {"position_biased_input", false},
          {"type_vocab_size", 0},
          {"layer_norm_eps", 1e-7},
          {"initializer_range", init_std},
          {"num_labels", 3}};
}

TEST(OnnxExport, PositionBucketCountIsCheckedByLongInputs) {
  SKIP_WITHOUT_ONNX_RUNTIME();
  const fs::path dir = testing::make_temp_dir("onnx-buckets");
  // Weights large enough (std 0.3) that attention is far from uniform, so relative positions
  // move the logits.
  torch::manual_seed(3);
  model::SequenceClassifier with256 = model::create_classifier(deberta_config(256, 0.3), "256");
  // The same model with 128 buckets: every weight equal, the relative-embedding rows those of
  // distances −128..127 (rows 128..383 of 512), so inputs shorter than 65 tokens, which stay
  // inside both models' exact (un-bucketed) distances, give the same logits.
  model::SequenceClassifier with128 = model::create_classifier(deberta_config(128, 0.3), "128");
  {
    torch::NoGradGuard no_grad;
    auto from = with256->named_parameters();
    for (auto& p : with128->named_parameters()) {
      const torch::Tensor& w = from[p.key()];
      p.value().copy_(p.key() == "deberta.encoder.rel_embeddings.weight" ? w.narrow(0, 128, 256)
                                                                         : w);
    }
  }
  model::write_onnx(*with256, dir / "256.onnx");
  model::write_onnx(*with128, dir / "128.onnx");
  expect_valid_onnx(dir / "128.onnx");
  const std::vector<model::Batch> short_batch = {random_batch({60, 41, 23}, 300, 0, false, 11)};
  const std::vector<model::Batch> long_batch = {random_batch({300, 263, 150}, 300, 0, false, 12)};

  // Each export reproduces its own model, long inputs included.
  EXPECT_LE(max_difference(*with256, dir / "256.onnx", long_batch), kTolerance);
  EXPECT_LE(max_difference(*with128, dir / "128.onnx", long_batch), kTolerance);
  // Short inputs cannot tell the two apart ...
  EXPECT_LE(max_difference(*with256, dir / "128.onnx", short_batch), kTolerance);
  // ... the long ones must: the 128-bucket export fails the comparison with the 256-bucket model.
  const double wrong = max_difference(*with256, dir / "128.onnx", long_batch);
  EXPECT_GT(wrong, 100 * kTolerance) << "a graph with 128 buckets passed as the 256-bucket model";
}

TEST(OnnxExport, DebertaV2VariantsMatchCohex) {
  // DeBERTa-v2's other settings: absolute positions, token types, a narrower embedding with
  // embed_proj, separate positional projections (share_att_key false), clamped rather than
  // bucketed relative positions, the ConvLayer after layer 0, a tanh-approximated GELU.
  SKIP_WITHOUT_ONNX_RUNTIME();
  Json c = deberta_config(-1, 0.3);
  c["max_relative_positions"] = 64;
  c["position_biased_input"] = true;
  c["type_vocab_size"] = 2;
  c["embedding_size"] = 16;
  c["share_att_key"] = false;
  c["conv_kernel_size"] = 3;
  c["hidden_act"] = "gelu_new";
  c["norm_rel_ebd"] = "none";
  const fs::path dir = testing::make_temp_dir("onnx-v2");
  for (int64_t layers : {1, 3}) {
    c["num_hidden_layers"] = layers;
    torch::manual_seed(5);
    model::SequenceClassifier m = model::create_classifier(c, "v2");
    const fs::path file = dir / (std::to_string(layers) + ".onnx");
    model::write_onnx(*m, file);
    expect_valid_onnx(file);
    const std::vector<model::Batch> batches = {random_batch({200, 170, 90}, 300, 0, true, 13)};
    EXPECT_LE(max_difference(*m, file, batches), kTolerance) << layers << " layers";
  }
}

TEST(OnnxExport, UnsupportedActivationIsAUserError) {
  Json c = deberta_config(256, 0.02);
  c["hidden_act"] = "laplace";
  model::SequenceClassifier m = model::create_classifier(c, "config.json");
  EXPECT_NE(testing::user_error_of([&] { model::onnx_model_bytes(*m); }).find("\"laplace\""),
            std::string::npos);
}

// The text of the first fenced block of `language` in `markdown`.
std::string fenced_block(const std::string& markdown, const std::string& language) {
  const std::string open = "```" + language + "\n";
  const size_t begin = markdown.find(open);
  if (begin == std::string::npos) return "";
  const size_t end = markdown.find("```", begin + open.size());
  return markdown.substr(begin + open.size(), end - begin - open.size());
}

TEST(OnnxExport, DocsNodeExampleRuns) {
  // docs/export-onnx.md's Node.js example exactly as written, in a folder laid out as a
  // reader's checkout (build/cohex, ../shared), with one change: the `npm install` line is not
  // run; the package bootstrap installed is found through NODE_PATH instead (no network).
  SKIP_WITHOUT_ONNX_RUNTIME();
  const std::string doc = read_file(testing::source_dir() / "docs" / "export-onnx.md");
  const std::string script = fenced_block(doc, "js");
  const std::string commands = fenced_block(doc, "sh");
  ASSERT_FALSE(script.empty()) << "docs/export-onnx.md has no ```js block";
  ASSERT_FALSE(commands.empty()) << "docs/export-onnx.md has no ```sh block";
  const fs::path root = testing::make_temp_dir("onnx-docs");
  const fs::path cwd = root / "checkout";
  fs::create_directories(cwd / "build");
  fs::create_symlink(COHEX_BINARY, cwd / "build" / "cohex");
  fs::create_directories(root / "shared" / "fixtures");
  fs::create_symlink(testing::fixtures_dir(), root / "shared" / "fixtures" / "hf-tiny");
  write_file_atomic(cwd / "predict.js", script);
  std::string run;
  int npm_lines = 0;
  for (const std::string& line : split_lines(commands)) {
    if (line.rfind("npm install", 0) == 0) {
      ++npm_lines;
      continue;
    }
    if (!line.empty()) run += line + "\n";
  }
  EXPECT_EQ(npm_lines, 1) << "the example installs onnxruntime-node once";
  const testing::CommandResult r =
      run_command("cd " + shell_quote(cwd.string()) + " && export NODE_PATH=" +
                  shell_quote(node_modules().string()) + " && set -e && " + run);
  ASSERT_EQ(r.exit_code, 0) << run << "\n" << r.output;
  // One line per pair: the label by id2label, then the logits.
  EXPECT_TRUE(std::regex_search(r.output, std::regex("(entailment|neutral|contradiction) \\[")))
      << r.output;
}

}  // namespace
}  // namespace cohex
