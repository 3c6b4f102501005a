// Int8 dynamic quantization (model/quantize.h, model/linear.h): the engine choice and its
// refusal, and one Linear layer's int8 forward against its float32 forward.

#include "model/quantize.h"

#include <gtest/gtest.h>
#include <torch/torch.h>

#include <stdexcept>

#include "model/linear.h"
#include "tests/testing.h"

namespace cohex::model {
namespace {

using testing::user_error_of;

TEST(Int8Engine, PrefersOnednnThenFbgemmThenQnnpack) {
  EXPECT_EQ(int8_engine({at::QEngine::QNNPACK, at::QEngine::ONEDNN}, "x"), at::QEngine::ONEDNN);
  EXPECT_EQ(int8_engine({at::QEngine::QNNPACK, at::QEngine::FBGEMM}, "x"), at::QEngine::FBGEMM);
  EXPECT_EQ(int8_engine({at::QEngine::NoQEngine, at::QEngine::QNNPACK}, "x"), at::QEngine::QNNPACK);
}

TEST(Int8Engine, NoEngineIsAUserErrorNamingWhatWasFound) {
  const std::string none = user_error_of([] { int8_engine({}, "--quantize int8"); });
  EXPECT_NE(none.find("--quantize int8: this LibTorch has no quantized engine"), std::string::npos)
      << none;
  EXPECT_NE(none.find("found none"), std::string::npos) << none;
  const std::string only_none =
      user_error_of([] { int8_engine({at::QEngine::NoQEngine}, "--quantize int8"); });
  EXPECT_NE(only_none.find("found none"), std::string::npos) << only_none;
}

TEST(Int8Engine, NamesAreLibTorchsLowerCaseSpellings) {
  EXPECT_EQ(engine_name(at::QEngine::ONEDNN), "onednn");
  EXPECT_EQ(engine_name(at::QEngine::QNNPACK), "qnnpack");
}

TEST(Int8Engine, ThisLibTorchHasOne) {
  // Debian's LibTorch has onednn and qnnpack; the int8 tests below need one of them.
  const std::vector<at::QEngine> supported = at::globalContext().supportedQEngines();
  const at::QEngine e = int8_engine(supported, "test");
  EXPECT_TRUE(e == at::QEngine::ONEDNN || e == at::QEngine::FBGEMM || e == at::QEngine::QNNPACK);
}

// A model holding one Linear layer, as the encoders register theirs.
struct OneLinear : SequenceClassifierImpl {
  OneLinear() { dense = register_module("dense", Linear(64, 48)); }
  torch::Tensor encode(const Batch&) override { return {}; }
  torch::Tensor classify(const torch::Tensor& h) override { return dense(h); }
  const ClassifierConfig& config() const override { return config_; }
  bool uses_token_type_ids() const override { return false; }
  Linear dense{nullptr};
  ClassifierConfig config_;
};

TEST(Int8Linear, CloseToFloat32AndOnlyForwardChanges) {
  torch::manual_seed(3);
  OneLinear m;
  const torch::Tensor weight = m.dense->weight.detach().clone();
  const torch::Tensor bias = m.dense->bias.detach().clone();
  const torch::Tensor x = torch::randn({2, 5, 64});
  torch::NoGradGuard no_grad;
  const torch::Tensor fp32 = m.classify(x);
  EXPECT_FALSE(m.dense->is_int8());
  const QuantizeReport report = quantize_model(m, Quantize::kInt8);
  EXPECT_EQ(report.layers, 1);
  EXPECT_FALSE(report.engine.empty());
  // Per-row symmetric int8: at most half a step (max |w| / 254) off per weight.
  const double half_step = weight.abs().max().item<double>() / 254.0;
  EXPECT_GT(report.max_weight_err, 0.0);
  EXPECT_LE(report.max_weight_err, half_step * 1.0001);
  EXPECT_TRUE(m.dense->is_int8());
  EXPECT_FALSE(m.is_training());
  const torch::Tensor int8 = m.classify(x);
  ASSERT_EQ(int8.sizes(), fp32.sizes());
  EXPECT_EQ(int8.scalar_type(), torch::kFloat32);
  // The quantized path ran (not the float32 one), and its error is that of 8-bit operands:
  // relative Frobenius error under 2% (measured about 0.5%).
  const double rel = ((int8 - fp32).norm() / fp32.norm()).item<double>();
  EXPECT_GT(rel, 0.0);
  EXPECT_LT(rel, 0.02);
  // The parameters are those loaded; only forward changed.
  EXPECT_TRUE(torch::equal(m.dense->weight, weight));
  EXPECT_TRUE(torch::equal(m.dense->bias, bias));
}

TEST(Int8Linear, TrainModeIsRefused) {
  OneLinear m;
  quantize_model(m, Quantize::kInt8);
  m.train();
  EXPECT_THROW(m.classify(torch::randn({1, 64})), std::logic_error);
}

TEST(Int8Linear, NoneChangesNothing) {
  OneLinear m;
  const QuantizeReport report = quantize_model(m, Quantize::kNone);
  EXPECT_EQ(report.layers, 0);
  EXPECT_TRUE(report.engine.empty());
  EXPECT_FALSE(m.dense->is_int8());
  EXPECT_EQ(quantize_name(Quantize::kNone), "none");
  EXPECT_EQ(quantize_name(Quantize::kInt8), "int8");
}

}  // namespace
}  // namespace cohex::model
