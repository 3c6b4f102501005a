#include "train/grad_reducer.h"

#include <torch/csrc/autograd/function.h>
#include <torch/csrc/autograd/function_hook.h>
#include <torch/csrc/autograd/variable.h>
#include <torch/torch.h>

#include <utility>

#include "train/distributed.h"

namespace cohex::train {
namespace {

// Calls back when a parameter's AccumulateGrad has run: its .grad is then final for the step
// (autograd sums every incoming gradient before the accumulator runs, once per backward).
class ReadyHook : public torch::autograd::FunctionPostHook {
 public:
  explicit ReadyHook(std::function<void()> ready) : ready_(std::move(ready)) {}
  torch::autograd::variable_list operator()(const torch::autograd::variable_list& outputs,
                                            const torch::autograd::variable_list&) override {
    ready_();
    return outputs;
  }

 private:
  std::function<void()> ready_;
};

}  // namespace

OverlappedGradientAverage::OverlappedGradientAverage(ProcessGroup& group,
                                                     std::vector<torch::Tensor> params,
                                                     int64_t bucket_bytes)
    : group_(group), params_(std::move(params)), bucket_of_(params_.size()) {
  // Buckets from the last parameter to the first, each of one dtype, at least one parameter.
  int64_t bytes = 0;
  for (size_t k = params_.size(); k-- > 0;) {
    const torch::Tensor& p = params_[k];
    const int64_t size = static_cast<int64_t>(p.nbytes());
    if (buckets_.empty() || bytes + size > bucket_bytes ||
        params_[buckets_.back().params.front()].scalar_type() != p.scalar_type()) {
      buckets_.emplace_back();
      bytes = 0;
    }
    buckets_.back().params.push_back(k);
    bytes += size;
    bucket_of_[k] = buckets_.size() - 1;
  }
  for (Bucket& b : buckets_) b.pending = b.params.size();
  for (size_t k = 0; k < params_.size(); ++k) {
    if (!params_[k].requires_grad()) continue;
    auto accumulator = torch::autograd::impl::grad_accumulator(params_[k]);
    hooks_.push_back(
        accumulator->add_post_hook(std::make_unique<ReadyHook>([this, k] { ready(k); })));
    accumulators_.push_back(std::move(accumulator));
  }
}

OverlappedGradientAverage::~OverlappedGradientAverage() {
  for (size_t i = 0; i < accumulators_.size(); ++i) accumulators_[i]->del_post_hook(hooks_[i]);
}

void OverlappedGradientAverage::ready(size_t param) {
  Bucket& bucket = buckets_[bucket_of_[param]];
  if (bucket.pending > 0) --bucket.pending;
  // Start every bucket that is complete, in order; a later complete bucket waits its turn.
  while (next_ < buckets_.size() && buckets_[next_].pending == 0) start(buckets_[next_++]);
}

void OverlappedGradientAverage::start(Bucket& bucket) {
  torch::NoGradGuard no_grad;
  std::vector<torch::Tensor> views;
  for (size_t k : bucket.params) {
    torch::Tensor& p = params_[k];
    if (!p.grad().defined()) p.mutable_grad() = torch::zeros_like(p);
    views.push_back(p.grad().reshape({-1}));
  }
  bucket.flat = torch::cat(views, /*dim=*/0);
  bucket.wait = group_.sum_in_place_async(bucket.flat);
}

void OverlappedGradientAverage::finish() {
  torch::NoGradGuard no_grad;
  while (next_ < buckets_.size()) start(buckets_[next_++]);
  const double scale = 1.0 / group_.world_size();
  for (Bucket& b : buckets_) {
    b.wait();
    b.flat.mul_(scale);
    int64_t offset = 0;
    for (size_t k : b.params) {
      torch::Tensor g = params_[k].grad();
      const int64_t n = g.numel();
      g.copy_(b.flat.narrow(/*dim=*/0, offset, n).view_as(g));
      offset += n;
    }
    b.flat = torch::Tensor();
    b.wait = nullptr;
    b.pending = b.params.size();
  }
  next_ = 0;
}

}  // namespace cohex::train
