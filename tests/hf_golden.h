#pragma once
// Helpers for the tests that compare cohex's models with the Hugging Face golden fixtures
// (fixtures/hf-tiny/<model>.golden.json): JSON to tensors, and a model folder loaded from each
// of its two weight files.

#include <gtest/gtest.h>
#include <torch/torch.h>

#include <filesystem>
#include <string>
#include <vector>

#include "core/json_fields.h"
#include "model/auto.h"
#include "model/batching.h"
#include "model/weights.h"
#include "tests/testing.h"

namespace cohex::testing {

/// [[int, ...], ...] (equal row lengths) → int64 [rows, cols].
inline torch::Tensor golden_int_tensor(const Json& rows) {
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

/// [float, ...] or [[float, ...], ...] → float32 tensor of that shape.
inline torch::Tensor golden_float_tensor(const Json& values) {
  std::vector<float> flat;
  int64_t rows = 0;
  bool nested = !values.empty() && values[0].is_array();
  for (const auto& v : values) {
    if (nested) {
      for (const auto& x : v) flat.push_back(x.get<float>());
      ++rows;
    } else {
      flat.push_back(v.get<float>());
    }
  }
  auto t = torch::tensor(flat, torch::kFloat32);
  return nested ? t.view({rows, -1}) : t;
}

inline double max_abs_diff(const torch::Tensor& a, const torch::Tensor& b) {
  return (a - b).abs().max().item<double>();
}

/// A fixture folder and its golden file, with the model loaded from model.safetensors
/// (load_pretrained) and, separately, from pytorch_model.bin.
struct GoldenModel {
  std::filesystem::path dir;
  Json golden;
  model::LoadedModel loaded;           // from model.safetensors
  model::SequenceClassifier from_bin;  // the same config, weights from pytorch_model.bin
  model::LoadReport bin_report;

  explicit GoldenModel(const std::string& name) {
    dir = fixtures_dir() / name;
    golden = read_json_file((fixtures_dir() / (name + ".golden.json")).string());
    model::LoadOptions quiet;
    quiet.quiet = true;
    loaded = model::load_pretrained(dir, quiet);
    Json config = read_json_file((dir / "config.json").string());
    from_bin = model::create_classifier(config, (dir / "config.json").string());
    bin_report = model::load_weights(*from_bin, model::read_pytorch_bin(dir / "pytorch_model.bin"),
                                     "pytorch_model.bin", from_bin->config().initializer_range);
    from_bin->eval();
  }

  /// The batch of one case, from its golden ids (not from the tokenizer).
  model::Batch case_batch(const Json& c) const {
    model::Encoding e;
    e.input_ids = c.at("input_ids").get<std::vector<long long>>();
    if (c.contains("token_type_ids") && !c.at("token_type_ids").is_null()) {
      e.token_type_ids = c.at("token_type_ids").get<std::vector<long long>>();
    } else {
      e.token_type_ids.assign(e.input_ids.size(), 0);
    }
    return model::collate({&e}, loaded.tokenizer->pad_id(), loaded.model->uses_token_type_ids());
  }
};

/// Every case: logits and the first token's last hidden state within the golden atol.
inline void expect_golden_cases(GoldenModel& g) {
  torch::NoGradGuard no_grad;
  const double atol = g.golden.at("atol").get<double>();
  const auto& cases = g.golden.at("cases");
  ASSERT_GE(cases.size(), 15u);
  for (size_t i = 0; i < cases.size(); ++i) {
    const auto& c = cases[i];
    model::Batch batch = g.case_batch(c);
    torch::Tensor hidden = g.loaded.model->encode(batch);  // [1, seq, hidden]
    torch::Tensor logits = g.loaded.model->classify(hidden)[0];
    torch::Tensor want_logits = golden_float_tensor(c.at("logits"));
    ASSERT_EQ(logits.sizes(), want_logits.sizes()) << "case " << i;
    EXPECT_LE(max_abs_diff(logits, want_logits), atol) << "case " << i << " logits";
    torch::Tensor cls = hidden[0][0];
    torch::Tensor want_cls = golden_float_tensor(c.at("last_hidden_state_cls"));
    ASSERT_EQ(cls.sizes(), want_cls.sizes()) << "case " << i;
    EXPECT_LE(max_abs_diff(cls, want_cls), atol) << "case " << i << " last_hidden_state_cls";
    // forward() in eval mode: the last layer for the first token only, the same logits.
    EXPECT_EQ(g.loaded.model->encode_for_head(batch).size(1), 1) << "case " << i;
    EXPECT_LE(max_abs_diff(g.loaded.model->forward(batch)[0], want_logits), atol)
        << "case " << i << " forward logits";
  }
}

/// The golden padded batch: collating cases 0-3 reproduces its tensors, and its logits match.
inline void expect_golden_padded_batch(GoldenModel& g) {
  torch::NoGradGuard no_grad;
  const auto& pb = g.golden.at("padded_batch");
  const auto& cases = g.golden.at("cases");
  const int64_t rows = static_cast<int64_t>(pb.at("input_ids").size());
  std::vector<model::Encoding> encodings;
  for (int64_t r = 0; r < rows; ++r) {
    encodings.push_back(
        g.loaded.tokenizer->encode_pair(cases[r].at("premise").get<std::string>(),
                                        cases[r].at("hypothesis").get<std::string>(), 0));
  }
  std::vector<const model::Encoding*> ptrs;
  for (const auto& e : encodings) ptrs.push_back(&e);
  model::Batch batch =
      model::collate(ptrs, g.loaded.tokenizer->pad_id(), g.loaded.model->uses_token_type_ids());
  EXPECT_TRUE(torch::equal(batch.input_ids, golden_int_tensor(pb.at("input_ids"))));
  EXPECT_TRUE(torch::equal(batch.attention_mask, golden_int_tensor(pb.at("attention_mask"))));
  if (pb.contains("token_type_ids")) {
    ASSERT_TRUE(batch.token_type_ids.defined());
    EXPECT_TRUE(torch::equal(batch.token_type_ids, golden_int_tensor(pb.at("token_type_ids"))));
  }
  torch::Tensor logits = g.loaded.model->forward(batch);
  torch::Tensor want = golden_float_tensor(pb.at("logits"));
  ASSERT_EQ(logits.sizes(), want.sizes());
  EXPECT_LE(max_abs_diff(logits, want), g.golden.at("atol").get<double>());
}

/// model.safetensors and pytorch_model.bin load every parameter and give identical logits.
inline void expect_safetensors_equals_bin(GoldenModel& g) {
  torch::NoGradGuard no_grad;
  EXPECT_TRUE(g.loaded.report.missing.empty());
  EXPECT_TRUE(g.bin_report.missing.empty());
  const auto& cases = g.golden.at("cases");
  for (size_t i = 0; i < cases.size(); ++i) {
    model::Batch batch = g.case_batch(cases[i]);
    EXPECT_TRUE(torch::equal(g.loaded.model->forward(batch), g.from_bin->forward(batch)))
        << "case " << i;
  }
}

}  // namespace cohex::testing
