// The overlapped gradient average: the accumulators' hooks start the buckets while
// backward runs, and what finish() writes back is the average. One rank on loopback (the sum is
// then the gradient itself); the two-rank equivalence with one process is
// DistributedTest.TwoRanksTrainLikeOneProcessWithTheGlobalBatch.

#include <gtest/gtest.h>
#include <torch/torch.h>
#include <unistd.h>

#include "train/distributed.h"
#include "train/grad_reducer.h"

namespace cohex::train {
namespace {

TEST(OverlappedGradientAverage, BucketsStartDuringBackwardAndFinishWritesTheAverage) {
  DistEnv env;
  env.world_size = 1;
  env.rank = 0;
  env.master_addr = "127.0.0.1";
  env.master_port = 28500 + static_cast<int>(::getpid() % 400);
  ProcessGroup group(env, /*timeout_s=*/30);
  torch::manual_seed(0);
  torch::nn::Sequential net(torch::nn::Linear(4, 8), torch::nn::ReLU(), torch::nn::Linear(8, 3));
  torch::nn::Linear unused(3, 2);  // never in the forward pass: its buckets wait for finish()
  std::vector<torch::Tensor> params = net->parameters();
  for (const auto& p : unused->parameters()) params.push_back(p);
  // One byte per bucket: every parameter is its own bucket (6).
  OverlappedGradientAverage reducer(group, params, /*bucket_bytes=*/1);
  ASSERT_EQ(reducer.buckets(), 6u);
  for (int step = 0; step < 2; ++step) {
    SCOPED_TRACE(step);
    for (auto& p : params) p.mutable_grad() = torch::Tensor();
    torch::Tensor loss = net->forward(torch::randn({5, 4})).pow(2).sum();
    loss.backward();
    // Buckets go last parameter first: the unused Linear's two come first and are never
    // reached, so nothing may start before finish(), in bucket order.
    EXPECT_EQ(reducer.started(), 0u);
    std::vector<torch::Tensor> expected;
    for (size_t k = 0; k < 4; ++k) expected.push_back(params[k].grad().clone());
    reducer.finish();
    for (size_t k = 0; k < 4; ++k) EXPECT_TRUE(torch::equal(params[k].grad(), expected[k])) << k;
    for (size_t k = 4; k < 6; ++k) EXPECT_EQ(params[k].grad().abs().sum().item<double>(), 0.0);
    EXPECT_EQ(reducer.started(), 0u);  // reset for the next step
  }
  // With the unused parameters first in the list (so last in bucket order), backward starts
  // the four reached buckets itself.
  std::vector<torch::Tensor> reordered(params.begin() + 4, params.end());
  reordered.insert(reordered.end(), params.begin(), params.begin() + 4);
  OverlappedGradientAverage second(group, reordered, /*bucket_bytes=*/1);
  for (auto& p : reordered) p.mutable_grad() = torch::Tensor();
  net->forward(torch::randn({5, 4})).sum().backward();
  EXPECT_EQ(second.started(), 4u);
  second.finish();
}

}  // namespace
}  // namespace cohex::train
