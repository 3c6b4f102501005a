// Unit tests of the optimisation pieces against values computed by hand or independently.

#include "train/optimizer.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/error.h"

namespace cohex::train {
namespace {

// p = [1, -2, 0.5], gradients g1 = [0.1, -0.2, 0.3] then g2 = [-0.4, 0.5, 0], lr 0.5 then 0.25,
// β = (0.9, 0.999), ε = 1e-8, weight decay 0.5. Expected values from a float64 script of the
// transformers 4.28 formulas (m, v moments; step_size = lr·sqrt(1−β2^t)/(1−β1^t);
// p −= step_size·m/(sqrt(v)+ε); then p −= lr·wd·p). By hand for step 1, element 0: m/sqrt(v) =
// 0.1g/(sqrt(0.001)|g|) so the Adam update is lr·sign(g) = 0.5, p = 0.5, then ×(1 − 0.25) = 0.375.
constexpr double kDecayStep1[3] = {0.37500118585037256, -1.1250005929261238, 3.952842908411247e-07};
constexpr double kDecayStep2[3] = {0.45051733306726066, -1.0811100509545795, -0.14657474263759418};
constexpr double kNoDecayStep1[3] = {0.5000015811338301, -1.5000007905681652,
                                     5.270457211214996e-07};
constexpr double kNoDecayStep2[3] = {0.6398773473603269, -1.6105545415901321, -0.16751385982439163};

torch::Tensor make_param() { return torch::tensor({1.0f, -2.0f, 0.5f}).set_requires_grad(true); }

void set_grad(torch::Tensor& p, std::vector<float> g) { p.mutable_grad() = torch::tensor(g); }

void expect_values(const torch::Tensor& t, const double* expected) {
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(t[i].item<double>(), expected[i], 1e-6) << "index " << i;
}

TEST(AdamW, MatchesTransformersFormulaWithDecoupledDecayAfterTheUpdate) {
  torch::Tensor p = make_param();
  torch::Tensor q = make_param();
  AdamW opt({{"w", p, /*decay=*/true}, {"b", q, /*decay=*/false}},
            AdamWOptions{0.9, 0.999, 1e-8, /*weight_decay=*/0.5});
  set_grad(p, {0.1f, -0.2f, 0.3f});
  set_grad(q, {0.1f, -0.2f, 0.3f});
  opt.step(0.5);
  expect_values(p, kDecayStep1);
  expect_values(q, kNoDecayStep1);
  set_grad(p, {-0.4f, 0.5f, 0.0f});
  set_grad(q, {-0.4f, 0.5f, 0.0f});
  opt.step(0.25);
  expect_values(p, kDecayStep2);
  expect_values(q, kNoDecayStep2);
}

TEST(AdamW, FusedPassAgreesWithTheReferenceOperations) {
  // A contiguous float32 parameter takes the fused single pass; the same values stored
  // transposed (not contiguous) take the reference's tensor operations. Three steps with decay
  // and without must agree to float rounding (a vectorised kernel may fuse a multiply-add).
  torch::manual_seed(3);
  const torch::Tensor init = torch::randn({64, 48});
  for (bool decay : {true, false}) {
    torch::Tensor fused = init.clone().set_requires_grad(true);
    torch::Tensor strided = init.t().contiguous().t().set_requires_grad(true);
    ASSERT_FALSE(strided.is_contiguous());
    AdamWOptions options{0.9, 0.999, 1e-8, /*weight_decay=*/0.1};
    AdamW a({{"w", fused, decay}}, options);
    AdamW b({{"w", strided, decay}}, options);
    for (int step = 0; step < 3; ++step) {
      const torch::Tensor g = torch::randn({64, 48});
      fused.mutable_grad() = g.clone();
      strided.mutable_grad() = g.t().contiguous().t();
      a.step(1e-2);
      b.step(1e-2);
    }
    EXPECT_TRUE(torch::allclose(fused, strided, /*rtol=*/1e-6, /*atol=*/1e-7));
    EXPECT_FALSE(torch::equal(fused, init));  // the updates did happen
    EXPECT_TRUE(torch::allclose(a.state().at("exp_avg_sq.w"), b.state().at("exp_avg_sq.w"),
                                /*rtol=*/1e-6, /*atol=*/1e-12));
  }
}

TEST(AdamW, DecayBeforeTheUpdateWouldGiveOtherNumbers) {
  // torch.optim.AdamW decays first: p·(1 − lr·wd) − update = 1·0.75 − 0.5 = 0.25, not 0.375.
  torch::Tensor p = make_param();
  AdamW opt({{"w", p, true}}, AdamWOptions{0.9, 0.999, 1e-8, 0.5});
  set_grad(p, {0.1f, -0.2f, 0.3f});
  opt.step(0.5);
  EXPECT_GT(std::abs(p[0].item<double>() - 0.25), 0.1);
}

TEST(AdamW, SkipsParametersWithoutGradient) {
  torch::Tensor p = make_param();
  torch::Tensor q = make_param();
  AdamW opt({{"p", p, true}, {"q", q, true}}, AdamWOptions{0.9, 0.999, 1e-8, 0.5});
  set_grad(p, {0.1f, -0.2f, 0.3f});
  opt.step(0.5);
  EXPECT_TRUE(torch::equal(q, make_param()));
  auto state = opt.state();
  EXPECT_EQ(state.count("exp_avg.q"), 0u);
  EXPECT_EQ(state.at("step.p").item<int64_t>(), 1);
}

TEST(AdamW, StateRoundTripContinuesBitIdentically) {
  torch::Tensor a = make_param();
  AdamW opt_a({{"w", a, true}}, AdamWOptions{0.9, 0.999, 1e-8, 0.1});
  set_grad(a, {0.1f, -0.2f, 0.3f});
  opt_a.step(0.5);

  torch::Tensor b = a.detach().clone().set_requires_grad(true);
  AdamW opt_b({{"w", b, true}}, AdamWOptions{0.9, 0.999, 1e-8, 0.1});
  opt_b.load_state(opt_a.state(), "test");

  set_grad(a, {-0.4f, 0.5f, 0.0f});
  set_grad(b, {-0.4f, 0.5f, 0.0f});
  opt_a.step(0.25);
  opt_b.step(0.25);
  EXPECT_TRUE(torch::equal(a, b));
}

TEST(AdamW, LoadStateRejectsForeignTensors) {
  torch::Tensor a = make_param();
  AdamW opt({{"w", a, true}}, AdamWOptions{});
  model::TensorMap state = {{"exp_avg.other", torch::zeros({3})}};
  EXPECT_THROW(opt.load_state(state, "x"), UserError);
  model::TensorMap wrong = {{"step.w", torch::tensor({int64_t{1}})},
                            {"exp_avg.w", torch::zeros({4})},
                            {"exp_avg_sq.w", torch::zeros({4})}};
  EXPECT_THROW(opt.load_state(wrong, "x"), UserError);
}

TEST(AdamW, ZeroGradUndefinesGradients) {
  torch::Tensor p = make_param();
  AdamW opt({{"w", p, true}}, AdamWOptions{});
  set_grad(p, {1, 1, 1});
  opt.zero_grad();
  EXPECT_FALSE(p.grad().defined());
}

// A module laid out like a Hugging Face encoder layer.
struct ToyLayerImpl : torch::nn::Module {
  ToyLayerImpl() {
    dense = register_module("dense", torch::nn::Linear(2, 2));
    norm = register_module("LayerNorm", torch::nn::LayerNorm(torch::nn::LayerNormOptions({2})));
    other_norm = register_module("ln_f", torch::nn::LayerNorm(torch::nn::LayerNormOptions({2})));
    scale = register_parameter("scale", torch::ones({2}));
  }
  torch::nn::Linear dense{nullptr};
  torch::nn::LayerNorm norm{nullptr}, other_norm{nullptr};
  torch::Tensor scale;
};
TORCH_MODULE(ToyLayer);

TEST(NoDecayRule, BiasesAndLayerNormParametersAreExempt) {
  auto root = std::make_shared<torch::nn::Module>();
  root->register_module("layer", ToyLayer());
  auto params = named_parameters_for_decay(*root);
  std::map<std::string, bool> decay;
  for (const auto& p : params) decay[p.name] = p.decay;
  EXPECT_EQ(decay.size(), 7u);
  EXPECT_TRUE(decay.at("layer.dense.weight"));
  EXPECT_FALSE(decay.at("layer.dense.bias"));
  EXPECT_FALSE(decay.at("layer.LayerNorm.weight"));
  EXPECT_FALSE(decay.at("layer.LayerNorm.bias"));
  EXPECT_FALSE(decay.at("layer.ln_f.weight"));  // an nn.LayerNorm by type, whatever its name
  EXPECT_TRUE(decay.at("layer.scale"));
}

TEST(LrSchedule, LinearWithWarmupByHand) {
  LrSchedule s{ScheduleKind::kLinear, /*base_lr=*/1.0, /*warmup_steps=*/2, /*total_steps=*/10};
  // warm-up: 0/2, 1/2; then (10 − step)/8.
  const double expected[] = {0.0,     0.5,     1.0,     7.0 / 8, 6.0 / 8,
                             5.0 / 8, 4.0 / 8, 3.0 / 8, 2.0 / 8, 1.0 / 8};
  for (int i = 0; i < 10; ++i) EXPECT_DOUBLE_EQ(s.rate(i), expected[i]) << "step " << i;
  EXPECT_DOUBLE_EQ(s.rate(10), 0.0);
  EXPECT_DOUBLE_EQ(s.rate(12), 0.0);
}

TEST(LrSchedule, LinearWithoutWarmupMatchesTheGoldenTrajectoryShape) {
  // 6 steps from 0.001: 0.001, 0.000833…, …, 0.000166… (the fixture's lr values).
  LrSchedule s{ScheduleKind::kLinear, 0.001, 0, 6};
  EXPECT_DOUBLE_EQ(s.rate(0), 0.001);
  EXPECT_NEAR(s.rate(1), 0.0008333333333333334, 1e-18);
  EXPECT_NEAR(s.rate(5), 0.00016666666666666666, 1e-18);
}

TEST(LrSchedule, OtherKinds) {
  LrSchedule c{ScheduleKind::kConstant, 2.0, 5, 10};
  EXPECT_DOUBLE_EQ(c.rate(0), 2.0);
  LrSchedule cw{ScheduleKind::kConstantWithWarmup, 2.0, 4, 10};
  EXPECT_DOUBLE_EQ(cw.rate(1), 0.5);
  EXPECT_DOUBLE_EQ(cw.rate(9), 2.0);
  LrSchedule cos{ScheduleKind::kCosine, 1.0, 0, 4};
  EXPECT_DOUBLE_EQ(cos.rate(0), 1.0);
  EXPECT_NEAR(cos.rate(2), 0.5, 1e-15);  // half way: 0.5·(1 + cos(π/2))
  EXPECT_NEAR(cos.rate(4), 0.0, 1e-15);
}

TEST(ClipGradNorm, ScalesByMaxNormOverTotalNorm) {
  torch::Tensor a = torch::zeros({2}).set_requires_grad(true);
  torch::Tensor b = torch::zeros({1}).set_requires_grad(true);
  a.mutable_grad() = torch::tensor({3.0f, 4.0f});
  b.mutable_grad() = torch::tensor({12.0f});
  std::vector<NamedParameter> params = {{"a", a, true}, {"b", b, true}};
  // total norm sqrt(9 + 16 + 144) = 13; coefficient 1 / (13 + 1e-6).
  double norm = clip_grad_norm(params, 1.0);
  EXPECT_NEAR(norm, 13.0, 1e-5);
  const double coef = 1.0 / (13.0 + 1e-6);
  EXPECT_NEAR(a.grad()[0].item<double>(), 3.0 * coef, 1e-7);
  EXPECT_NEAR(a.grad()[1].item<double>(), 4.0 * coef, 1e-7);
  EXPECT_NEAR(b.grad()[0].item<double>(), 12.0 * coef, 1e-7);
}

TEST(ClipGradNorm, LeavesSmallGradientsAlone) {
  torch::Tensor a = torch::zeros({2}).set_requires_grad(true);
  a.mutable_grad() = torch::tensor({0.3f, 0.4f});
  std::vector<NamedParameter> params = {{"a", a, true}};
  EXPECT_NEAR(clip_grad_norm(params, 1.0), 0.5, 1e-6);
  EXPECT_FLOAT_EQ(a.grad()[0].item<float>(), 0.3f);
  EXPECT_FLOAT_EQ(a.grad()[1].item<float>(), 0.4f);
}

TEST(ClipGradNorm, ZeroMaxNormOnlyMeasures) {
  torch::Tensor a = torch::zeros({2}).set_requires_grad(true);
  a.mutable_grad() = torch::tensor({30.0f, 40.0f});
  std::vector<NamedParameter> params = {{"a", a, true}};
  EXPECT_NEAR(clip_grad_norm(params, 0.0), 50.0, 1e-5);
  EXPECT_TRUE(torch::equal(a.grad(), torch::tensor({30.0f, 40.0f})));
}

// What Hugging Face Trainer's clip_grad_norm_ (PyTorch 1.13) computes, written out: the 2-norm
// of the stacked per-tensor 2-norms, and every gradient times clamp(max / (norm + 1e-6), 1), as
// float32 tensors. The trained weights depend on these bits, so they must equal it exactly.
TEST(ClipGradNorm, EqualsTheNormOfPerTensorNormsBitForBit) {
  torch::manual_seed(7);
  std::vector<NamedParameter> params;
  std::vector<torch::Tensor> expected;
  for (int64_t size : {5, 300, 17, 1024}) {
    torch::Tensor p = torch::zeros({size}).set_requires_grad(true);
    p.mutable_grad() = torch::randn({size}) * 3.0;
    params.push_back({"p" + std::to_string(size), p, true});
  }
  std::vector<torch::Tensor> norms;
  for (const auto& p : params) norms.push_back(torch::norm(p.tensor.grad(), 2));
  const torch::Tensor total = torch::norm(torch::stack(norms), 2);
  const torch::Tensor coef = torch::clamp_max(1.0 / (total + 1e-6), 1.0);
  for (const auto& p : params) expected.push_back(p.tensor.grad() * coef);

  EXPECT_EQ(clip_grad_norm(params, 1.0), total.item<double>());
  for (size_t i = 0; i < params.size(); ++i) {
    EXPECT_TRUE(torch::equal(params[i].tensor.grad(), expected[i])) << params[i].name;
  }
}

TEST(LabelSmoothing, ByHand) {
  // logits [1, 2, 3], label 0, ε = 0.1: −log p = lse − x with lse = 3 + ln(1 + e^−1 + e^−2),
  // loss = 0.9·(lse − 1) + 0.1·mean(lse − x).
  const double lse = 3.0 + std::log(1.0 + std::exp(-1.0) + std::exp(-2.0));
  const double expected = 0.9 * (lse - 1.0) + 0.1 * (lse - 2.0);
  torch::Tensor logits = torch::tensor({{1.0f, 2.0f, 3.0f}});
  torch::Tensor labels = torch::tensor({int64_t{0}});
  EXPECT_NEAR(label_smoothed_cross_entropy(logits, labels, 0.1).item<double>(), expected, 1e-6);
  EXPECT_NEAR(label_smoothed_cross_entropy(logits, labels, 0.0).item<double>(), lse - 1.0, 1e-6);
}

TEST(LabelSmoothing, EqualsTorchCrossEntropyWithLabelSmoothing) {
  // Independent reference: torch's own cross_entropy(label_smoothing=ε) spreads ε over all
  // classes the same way; the batch mean is over examples.
  torch::manual_seed(3);
  torch::Tensor logits = torch::randn({5, 3});
  torch::Tensor labels = torch::tensor({0, 2, 1, 1, 0}, torch::kInt64);
  torch::Tensor ours = label_smoothed_cross_entropy(logits, labels, 0.05);
  torch::Tensor ref = torch::nn::functional::cross_entropy(
      logits, labels, torch::nn::functional::CrossEntropyFuncOptions().label_smoothing(0.05));
  EXPECT_NEAR(ours.item<double>(), ref.item<double>(), 1e-6);
}

TEST(LabelSmoothing, IsDifferentiable) {
  torch::Tensor logits = torch::tensor({{0.5f, -0.5f, 0.0f}}).set_requires_grad(true);
  label_smoothed_cross_entropy(logits, torch::tensor({int64_t{1}}), 0.05).backward();
  ASSERT_TRUE(logits.grad().defined());
  // d/dx of the loss is softmax − target distribution, which sums to zero.
  EXPECT_NEAR(logits.grad().sum().item<double>(), 0.0, 1e-6);
}

}  // namespace
}  // namespace cohex::train
