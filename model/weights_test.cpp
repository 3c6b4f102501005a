#include "model/weights.h"

#include <gtest/gtest.h>

#include "core/error.h"
#include "tests/testing.h"

namespace cohex::model {
namespace {

TEST(Weights, SafetensorsAndPytorchBinAgree) {
  for (const char* name : {"deberta-v3-tiny", "bert-tiny", "roberta-tiny"}) {
    auto dir = testing::fixtures_dir() / name;
    TensorMap st = read_safetensors(dir / "model.safetensors");
    TensorMap bin = read_pytorch_bin(dir / "pytorch_model.bin");
    ASSERT_FALSE(st.empty()) << name;
    for (const auto& [key, t] : st) {
      auto it = bin.find(key);
      ASSERT_NE(it, bin.end()) << name << ": " << key;
      EXPECT_TRUE(torch::equal(t, it->second)) << name << ": " << key;
    }
  }
}

TEST(Weights, WriteReadRoundTrip) {
  auto dir = testing::make_temp_dir("weights");
  TensorMap m;
  m["a.weight"] = torch::randn({3, 5});
  m["b.bias"] = torch::arange(7, torch::kInt64);
  m["c.half"] = torch::randn({4}).to(torch::kFloat16);
  write_safetensors(dir / "model.safetensors", m, {{"format", "pt"}});
  TensorMap back = read_safetensors(dir / "model.safetensors");
  ASSERT_EQ(back.size(), 3u);
  EXPECT_TRUE(torch::equal(back["a.weight"], m["a.weight"]));
  EXPECT_TRUE(torch::equal(back["b.bias"], m["b.bias"]));
  EXPECT_EQ(back["c.half"].scalar_type(), torch::kFloat32);
  EXPECT_TRUE(torch::equal(back["c.half"], m["c.half"].to(torch::kFloat32)));
}

struct Tiny : torch::nn::Module {
  Tiny() {
    dense = register_module("dense", torch::nn::Linear(4, 3));
    LayerNorm =
        register_module("LayerNorm", torch::nn::LayerNorm(torch::nn::LayerNormOptions({3})));
  }
  torch::nn::Linear dense{nullptr};
  torch::nn::LayerNorm LayerNorm{nullptr};
};

TEST(Weights, LoadReportsMissingAndUnexpected) {
  Tiny m;
  TensorMap w;
  w["dense.weight"] = torch::ones({3, 4});
  w["extra.position_ids"] = torch::arange(3);
  auto report = load_weights(m, w, "mem", 0.02);
  EXPECT_TRUE(torch::equal(m.dense->weight, torch::ones({3, 4})));
  EXPECT_EQ(report.unexpected, std::vector<std::string>{"extra.position_ids"});
  EXPECT_EQ(report.missing,
            (std::vector<std::string>{"dense.bias", "LayerNorm.weight", "LayerNorm.bias"}));
  EXPECT_TRUE(torch::equal(m.dense->bias, torch::zeros({3})));
  EXPECT_TRUE(torch::equal(m.LayerNorm->weight, torch::ones({3})));
}

TEST(Weights, ShapeMismatchNamesTensor) {
  Tiny m;
  TensorMap w;
  w["dense.weight"] = torch::ones({4, 4});
  try {
    load_weights(m, w, "x/model.safetensors", 0.02);
    FAIL();
  } catch (const UserError& e) {
    EXPECT_NE(std::string(e.what()).find("\"dense.weight\""), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("x/model.safetensors"), std::string::npos);
  }
}

}  // namespace
}  // namespace cohex::model
