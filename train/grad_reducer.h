#pragma once
// Gradient averaging overlapped with backward, as PyTorch DDP's Reducer does it:
// the parameters are put in buckets in reverse order (backward produces their gradients
// roughly last layer first), and a bucket's all-reduce starts as soon as every gradient in it
// has been accumulated, on Gloo's threads, while autograd goes on with the layers below.

#include <torch/types.h>

#include <cstdint>
#include <functional>
#include <memory>
#include <vector>

namespace torch::autograd {
struct Node;
}

namespace cohex::train {

class ProcessGroup;

/// Hooks on the parameters' gradient accumulators, kept for its lifetime. Buckets start in
/// bucket order on every rank (a bucket waits for the ones before it), so that all ranks issue
/// the same collectives in the same order, whatever order their gradients arrive in.
class OverlappedGradientAverage {
 public:
  /// `params`: the optimiser's parameters, in its order; buckets of one dtype up to
  /// `bucket_bytes` (PyTorch DDP's 25 MiB), built from the last parameter to the first.
  OverlappedGradientAverage(ProcessGroup& group,
                            std::vector<torch::Tensor> params,
                            int64_t bucket_bytes = 25 << 20);
  ~OverlappedGradientAverage();
  OverlappedGradientAverage(const OverlappedGradientAverage&) = delete;
  OverlappedGradientAverage& operator=(const OverlappedGradientAverage&) = delete;

  /// After backward: starts the buckets not started yet (a parameter the batch did not reach
  /// contributes zeros, so that every rank reduces the same buckets), waits for all of them and
  /// writes the averages back into the gradients. Then ready for the next step.
  void finish();

  /// Buckets started so far in this step (all of them once backward reached every parameter).
  size_t started() const { return next_; }

  /// How many buckets the parameters were put in.
  size_t buckets() const { return buckets_.size(); }

 private:
  struct Bucket {
    std::vector<size_t> params;  // indices into params_
    torch::Tensor flat;          // the bucket's gradients while its all-reduce runs
    std::function<void()> wait;  // set once started
    size_t pending = 0;          // gradients not yet accumulated this step
  };
  void ready(size_t param);  // a parameter's gradient is complete (the accumulator's hook)
  void start(Bucket& bucket);

  ProcessGroup& group_;
  std::vector<torch::Tensor> params_;
  std::vector<size_t> bucket_of_;  // parameter -> bucket
  std::vector<Bucket> buckets_;
  size_t next_ = 0;  // the next bucket to start, in bucket order
  std::vector<std::shared_ptr<torch::autograd::Node>> accumulators_;  // kept alive, as DDP does
  std::vector<uintptr_t> hooks_;                                      // to remove them
};

}  // namespace cohex::train
