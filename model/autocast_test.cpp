// Bf16Autocast: matmuls in bfloat16 inside the guard, float32 outside, nesting, and a DeBERTa
// forward whose bf16 logits stay close to its float32 ones.

#include "model/autocast.h"

#include <gtest/gtest.h>
#include <torch/torch.h>

#include "model/auto.h"
#include "tests/testing.h"

namespace cohex::model {
namespace {

TEST(Bf16Autocast, LinearRunsInBfloat16OnlyInsideTheGuard) {
  torch::manual_seed(0);
  torch::nn::Linear linear(8, 4);
  const torch::Tensor x = torch::randn({3, 8});
  {
    Bf16Autocast autocast(true);
    EXPECT_EQ(linear(x).scalar_type(), torch::kBFloat16);
    {
      Bf16Autocast inner(true);
      EXPECT_EQ(torch::matmul(x, x.t()).scalar_type(), torch::kBFloat16);
    }
    // Still inside the outer guard after the inner one closed.
    EXPECT_EQ(linear(x).scalar_type(), torch::kBFloat16);
    // Parameters themselves stay float32.
    EXPECT_EQ(linear->weight.scalar_type(), torch::kFloat32);
  }
  EXPECT_EQ(linear(x).scalar_type(), torch::kFloat32);
  {
    Bf16Autocast off(false);
    EXPECT_EQ(linear(x).scalar_type(), torch::kFloat32);
  }
}

TEST(Bf16Autocast, DebertaLogitsStayCloseToFloat32AndGradientsFlow) {
  LoadedModel loaded = load_pretrained(testing::fixtures_dir() / "deberta-v3-tiny");
  SequenceClassifierImpl& net = *loaded.model;
  net.eval();
  Batch batch;
  batch.input_ids = torch::tensor({{1, 4, 18, 17, 41, 10, 6, 4, 15, 2}}, torch::kInt64);
  batch.attention_mask = torch::ones_like(batch.input_ids);
  torch::Tensor fp32, bf16;
  {
    torch::NoGradGuard no_grad;
    fp32 = net.forward(batch);
    Bf16Autocast autocast(true);
    bf16 = net.forward(batch);
  }
  EXPECT_EQ(bf16.scalar_type(), torch::kBFloat16);
  // bfloat16 keeps 8 significant bits: logits of size ~0.3 agree to a few hundredths.
  EXPECT_TRUE(torch::allclose(bf16.to(torch::kFloat32), fp32, /*rtol=*/0.0, /*atol=*/0.05))
      << bf16 << fp32;
  EXPECT_FALSE(torch::equal(bf16.to(torch::kFloat32), fp32));  // it did compute in bf16

  net.train();
  torch::Tensor loss;
  {
    Bf16Autocast autocast(true);
    loss = net.forward(batch).to(torch::kFloat32).logsumexp(/*dim=*/-1).sum();
  }
  loss.backward();
  int64_t with_grad = 0;
  for (const auto& p : net.parameters()) {
    if (p.grad().defined()) {
      ++with_grad;
      EXPECT_EQ(p.grad().scalar_type(), torch::kFloat32);
    }
  }
  EXPECT_GT(with_grad, 10);
}

}  // namespace
}  // namespace cohex::model
