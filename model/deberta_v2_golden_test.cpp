// DeBERTa-v3 against Hugging Face Transformers 4.27: the tiny random checkpoint in
// fixtures/hf-tiny/deberta-v3-tiny and the reference outputs in deberta-v3-tiny.golden.json
// (logits, first-token and mean last hidden state per case, a padded batch).

#include <gtest/gtest.h>

#include <algorithm>
#include <iostream>

#include "core/json_fields.h"
#include "model/deberta_v2.h"
#include "model/tokenizer.h"
#include "model/weights.h"
#include "tests/testing.h"

namespace cohex::model {
namespace {

namespace fs = std::filesystem;

torch::Tensor int_tensor(const Json& rows) {
  std::vector<int64_t> flat;
  int64_t n_rows = 0, n_cols = -1;
  for (const auto& row : rows) {
    if (n_cols < 0) n_cols = static_cast<int64_t>(row.size());
    EXPECT_EQ(static_cast<int64_t>(row.size()), n_cols);
    for (const auto& v : row) flat.push_back(v.get<int64_t>());
    ++n_rows;
  }
  return torch::tensor(flat, torch::kInt64).view({n_rows, n_cols});
}

torch::Tensor float_tensor(const Json& values) {
  std::vector<float> flat;
  for (const auto& v : values) flat.push_back(v.get<float>());
  return torch::tensor(flat, torch::kFloat32);
}

double max_abs_diff(const torch::Tensor& a, const torch::Tensor& b) {
  return (a - b).abs().max().item<double>();
}

struct Golden {
  fs::path dir;
  Json config;
  Json golden;
  TensorMap safetensors;
  std::shared_ptr<DebertaV2ClassifierImpl> model;      // from model.safetensors
  std::shared_ptr<DebertaV2ClassifierImpl> model_bin;  // from pytorch_model.bin
  LoadReport report;
};

std::shared_ptr<DebertaV2ClassifierImpl> load(const Golden& g,
                                              const TensorMap& weights,
                                              const std::string& source,
                                              const DebertaV2Options& options,
                                              LoadReport* report) {
  auto model = std::make_shared<DebertaV2ClassifierImpl>(
      parse_deberta_v2_config(g.config, (g.dir / "config.json").string()), options);
  LoadReport r = load_weights(*model, weights, source, model->config().initializer_range);
  if (report) *report = r;
  model->eval();
  return model;
}

const Golden& golden() {
  static const Golden* g = [] {
    auto* out = new Golden;
    const fs::path root = testing::fixtures_dir();
    out->dir = root / "deberta-v3-tiny";
    out->config = read_json_file((out->dir / "config.json").string());
    out->golden = read_json_file((root / "deberta-v3-tiny.golden.json").string());
    out->safetensors = read_safetensors(out->dir / "model.safetensors");
    out->model = load(*out, out->safetensors, "model.safetensors", {}, &out->report);
    out->model_bin = load(*out, read_pytorch_bin(out->dir / "pytorch_model.bin"),
                          "pytorch_model.bin", {}, nullptr);
    return out;
  }();
  return *g;
}

Batch case_batch(const Json& c) {
  Batch b;
  b.input_ids = int_tensor(Json::array({c.at("input_ids")}));
  b.attention_mask = torch::ones_like(b.input_ids);
  b.token_type_ids = int_tensor(Json::array({c.at("token_type_ids")}));
  return b;
}

TEST(DebertaV2Golden, CheckpointKeysAreExactlyTheModuleParameters) {
  const Golden& g = golden();
  EXPECT_TRUE(g.report.missing.empty()) << "missing: " << g.report.missing.front();
  // Only the position_ids buffer (a derived arange) is left over.
  EXPECT_EQ(g.report.unexpected, std::vector<std::string>{"deberta.embeddings.position_ids"});
  EXPECT_EQ(g.model->named_parameters().size() + 1, g.safetensors.size());
}

TEST(DebertaV2Golden, SafetensorsAndPytorchBinGiveIdenticalLogits) {
  const Golden& g = golden();
  torch::NoGradGuard no_grad;
  for (const auto& c : g.golden.at("cases")) {
    const Batch b = case_batch(c);
    EXPECT_TRUE(torch::equal(g.model->forward(b), g.model_bin->forward(b)));
  }
}

TEST(DebertaV2Golden, EveryCaseMatchesLogitsAndHiddenStates) {
  const Golden& g = golden();
  const double atol = g.golden.at("atol").get<double>();
  torch::NoGradGuard no_grad;
  int n = 0;
  double worst = 0;
  for (const auto& c : g.golden.at("cases")) {
    SCOPED_TRACE("case " + std::to_string(n++) + " (" + std::to_string(c.at("input_ids").size()) +
                 " tokens)");
    const Batch b = case_batch(c);
    const torch::Tensor hidden = g.model->encode(b);  // [1, seq, hidden]
    const torch::Tensor logits = g.model->classify(hidden)[0];
    const torch::Tensor cls = hidden[0][0];
    const torch::Tensor mean = hidden[0].mean(/*dim=*/0);
    const torch::Tensor want_logits = float_tensor(c.at("logits"));
    const torch::Tensor want_cls = float_tensor(c.at("last_hidden_state_cls"));
    const torch::Tensor want_mean = float_tensor(c.at("last_hidden_state_mean"));
    ASSERT_EQ(logits.sizes(), want_logits.sizes());
    ASSERT_EQ(cls.sizes(), want_cls.sizes());
    EXPECT_LE(max_abs_diff(logits, want_logits), atol) << logits << want_logits;
    // forward() in eval mode runs the last layer for the first token only.
    EXPECT_LE(max_abs_diff(g.model->forward(b)[0], want_logits), atol);
    EXPECT_LE(max_abs_diff(cls, want_cls), atol);
    EXPECT_LE(max_abs_diff(mean, want_mean), atol);
    worst = std::max({worst, max_abs_diff(logits, want_logits), max_abs_diff(cls, want_cls),
                      max_abs_diff(mean, want_mean)});
  }
  EXPECT_GE(n, 1);
  std::cout << "largest difference from the reference over " << n << " cases: " << worst << "\n";
}

TEST(DebertaV2Golden, PaddedBatchMatchesLogits) {
  const Golden& g = golden();
  const Json& pb = g.golden.at("padded_batch");
  Batch b;
  b.input_ids = int_tensor(pb.at("input_ids"));
  b.attention_mask = int_tensor(pb.at("attention_mask"));
  b.token_type_ids = int_tensor(pb.at("token_type_ids"));
  // The batch really is padded (else this test would repeat the per-case one).
  ASSERT_LT(b.attention_mask.sum().item<int64_t>(), b.attention_mask.numel());
  torch::NoGradGuard no_grad;
  const torch::Tensor logits = g.model->forward(b);
  std::vector<float> flat;
  for (const auto& row : pb.at("logits")) {
    for (const auto& v : row) flat.push_back(v.get<float>());
  }
  const torch::Tensor expected =
      torch::tensor(flat, torch::kFloat32).view({b.input_ids.size(0), -1});
  ASSERT_EQ(logits.sizes(), expected.sizes());
  EXPECT_LE(max_abs_diff(logits, expected), g.golden.at("atol").get<double>())
      << logits << expected;
}

TEST(DebertaV2Golden, UntrimmedRelativeTableGivesTheSameLogits) {
  // Projecting the whole relative-embedding table (as the reference does) and only the rows a
  // length can reach must agree, for the longest case (where the most rows are used).
  const Golden& g = golden();
  DebertaV2Options full;
  full.trim_relative_span = false;
  auto untrimmed = load(g, g.safetensors, "model.safetensors", full, nullptr);
  torch::NoGradGuard no_grad;
  for (const auto& c : g.golden.at("cases")) {
    const Batch b = case_batch(c);
    EXPECT_LE(max_abs_diff(g.model->forward(b), untrimmed->forward(b)), 1e-6);
  }
}

TEST(DebertaV2Golden, FirstTrainingStepMatchesLossAndGradientNorm) {
  // The golden "training" run (Hugging Face Trainer, dropout 0 in this config): its first batch
  // of 4 examples gives the label-smoothed loss and the gradient norm before clipping. Equal
  // values show that training mode and backward reproduce the reference, not only inference.
  const Golden& g = golden();
  const Json& training = g.golden.at("training");
  const int64_t batch_size = training.at("batch_size").get<int64_t>();
  const Json& first = training.at("trajectory").at(0);
  ASSERT_EQ(first.at("step").get<int>(), 1);
  auto model = load(g, g.safetensors, "model.safetensors", {}, nullptr);
  model->train();
  const auto tokenizer = load_tokenizer(g.dir);
  const std::vector<Coherence> label_of_output = coherence_labels(model->config());
  std::vector<Encoding> encodings;
  std::vector<int64_t> labels;
  for (int64_t i = 0; i < batch_size; ++i) {
    const Json& e = training.at("examples").at(i);
    encodings.push_back(tokenizer->encode_pair(e.at("premise").get<std::string>(),
                                               e.at("hypothesis").get<std::string>(), 0));
    const auto want = coherence_from_label_name(e.at("label").get<std::string>());
    ASSERT_TRUE(want.has_value());
    const auto at = std::find(label_of_output.begin(), label_of_output.end(), *want);
    ASSERT_NE(at, label_of_output.end());
    labels.push_back(at - label_of_output.begin());
  }
  size_t seq = 0;
  for (const auto& e : encodings) seq = std::max(seq, e.input_ids.size());
  Batch b;
  b.input_ids = torch::full({batch_size, static_cast<int64_t>(seq)},
                            static_cast<int64_t>(tokenizer->pad_id()), torch::kInt64);
  b.attention_mask = torch::zeros_like(b.input_ids);
  b.token_type_ids = torch::zeros_like(b.input_ids);
  for (int64_t i = 0; i < batch_size; ++i) {
    const auto& e = encodings[i];
    for (size_t t = 0; t < e.input_ids.size(); ++t) {
      b.input_ids[i][t] = static_cast<int64_t>(e.input_ids[t]);
      b.attention_mask[i][t] = 1;
      b.token_type_ids[i][t] = static_cast<int64_t>(e.token_type_ids[t]);
    }
  }
  const torch::Tensor loss = torch::nn::functional::cross_entropy(
      model->forward(b), torch::tensor(labels, torch::kInt64),
      torch::nn::functional::CrossEntropyFuncOptions().label_smoothing(
          training.at("label_smoothing").get<double>()));
  loss.backward();
  double squares = 0;
  for (const auto& p : model->parameters()) squares += p.grad().square().sum().item<double>();
  const double atol = training.at("atol").get<double>();
  std::cout << "step 1: loss differs from the reference by "
            << std::abs(loss.item<double>() - first.at("loss").get<double>())
            << ", gradient norm by "
            << std::abs(std::sqrt(squares) - first.at("grad_norm").get<double>()) << "\n";
  EXPECT_NEAR(loss.item<double>(), first.at("loss").get<double>(), atol);
  EXPECT_NEAR(std::sqrt(squares), first.at("grad_norm").get<double>(), atol);
}

}  // namespace
}  // namespace cohex::model
