#pragma once
// The optimisation pieces of Hugging Face Trainer 4.28 with its default optimiser (`adamw_hf`):
// AdamW with bias correction and decoupled weight decay, the no-decay parameter rule, learning
// rate schedules, total-norm gradient clipping and the label-smoothed loss.

#include <torch/torch.h>

#include <string>
#include <vector>

#include "model/weights.h"
#include "train/options.h"

namespace cohex::train {

/// One trainable parameter with its Hugging Face state-dict name.
struct NamedParameter {
  std::string name;      // e.g. "deberta.encoder.layer.0.attention.self.query_proj.weight"
  torch::Tensor tensor;  // the module's parameter (shares storage)
  bool decay = true;     // whether weight decay applies (see named_parameters_for_decay)
};

/// The module's trainable parameters in named_parameters() order, each marked for weight decay
/// as Hugging Face Trainer 4.28 does (`get_parameter_names(model, [nn.LayerNorm])` minus names
/// containing "bias"): no decay for any parameter whose name contains "bias", nor for the
/// parameters of LayerNorm modules (a torch::nn::LayerNorm, or a module registered under a name
/// containing "LayerNorm", which is how every Hugging Face architecture names its nn.LayerNorm).
std::vector<NamedParameter> named_parameters_for_decay(torch::nn::Module& module);

/// AdamW hyper-parameters (transformers 4.28 `AdamW` defaults apart from lr/weight_decay).
struct AdamWOptions {
  double beta1 = 0.9;         // first-moment decay
  double beta2 = 0.999;       // second-moment decay
  double eps = 1e-8;          // added to sqrt(v)
  double weight_decay = 0.0;  // decoupled decay for parameters with decay = true
  bool correct_bias = true;   // bias-corrected step size (transformers' default)
};

/// transformers 4.28 `optimization.AdamW` (the Trainer's `adamw_hf`), per parameter p with
/// gradient g and its own step count t:
///
///     m = β1·m + (1−β1)·g;  v = β2·v + (1−β2)·g²
///     step_size = lr · sqrt(1−β2^t) / (1−β1^t)          (lr alone without bias correction)
///     p = p − step_size · m / (sqrt(v) + ε)
///     p = p − lr·wd·p                                      (after the Adam update; decay groups)
///
/// A parameter whose gradient is undefined is skipped (its t does not advance), as in
/// transformers. Updates run in place under NoGradGuard, in one fused pass per contiguous
/// float32 parameter. The moments and step counts can be
/// exported and restored exactly for bit-identical resumption.
class AdamW {
 public:
  AdamW(std::vector<NamedParameter> params, AdamWOptions options);

  /// One update at learning rate `lr` (the schedule's rate for this step).
  void step(double lr);

  /// Sets every gradient to undefined (torch's zero_grad(set_to_none=true)).
  void zero_grad();

  /// The parameters, in the order given.
  const std::vector<NamedParameter>& params() const { return params_; }

  /// The optimiser state as tensors: "exp_avg.<name>", "exp_avg_sq.<name>" (F32, like the
  /// parameter) and "step.<name>" (an int64 scalar) for each parameter that has taken a step.
  model::TensorMap state() const;

  /// Restores a state() map. Throws UserError naming `source` and the tensor on a missing
  /// parameter entry or a shape mismatch; extra entries are an error too (a different model).
  void load_state(const model::TensorMap& state, const std::string& source);

 private:
  struct Moments {
    torch::Tensor exp_avg;     // m, like the parameter
    torch::Tensor exp_avg_sq;  // v, like the parameter
    long long step = 0;        // t: steps taken by this parameter
  };
  // The update of one contiguous float32 CPU parameter in a single pass; false (nothing done)
  // for any other layout, which then takes the reference's sequence of tensor operations.
  bool fused_update(torch::Tensor& p,
                    const torch::Tensor& grad,
                    Moments& m,
                    double step_size,
                    double lr_decay) const;

  std::vector<NamedParameter> params_;
  std::vector<Moments> moments_;
  AdamWOptions options_;
};

/// A learning-rate schedule as transformers' `get_scheduler` builds it (a LambdaLR over the
/// base rate). Steps are counted from 0: rate(0) is the rate of the first optimiser step.
struct LrSchedule {
  ScheduleKind kind = ScheduleKind::kLinear;  // linear | constant | constant_with_warmup | cosine
  double base_lr = 5e-5;                      // the peak rate
  long long warmup_steps = 0;                 // linear warm-up length
  long long total_steps = 1;                  // number of optimiser steps of the run

  /// The rate used by step `step` (0-based):
  ///   linear:  base·step/max(1,warmup) during warm-up, then
  ///            base·max(0, (total−step) / max(1, total−warmup))
  ///   constant: base (no warm-up, as transformers' "constant")
  ///   constant_with_warmup: warm-up, then base
  ///   cosine:  warm-up, then base·max(0, 0.5·(1 + cos(π·progress))) with
  ///            progress = (step−warmup)/max(1, total−warmup)  (num_cycles 0.5)
  double rate(long long step) const;
};

/// LibTorch's torch::nn::utils::clip_grad_norm_ (norm_type 2) over the defined gradients: the
/// 2-norm of all of them together (the norm of the per-tensor norms, as PyTorch 1.13's Python
/// clip_grad_norm_ that Hugging Face Trainer calls), then every gradient scaled by
/// clamp(max_norm / (norm + 1e-6), max = 1). Returns the norm before clipping. `max_norm` <= 0
/// only measures (a NaN or infinite norm then still scales the gradients to NaN: the loop stops
/// on such a norm before any step).
double clip_grad_norm(const std::vector<NamedParameter>& params, double max_norm);

/// The label-smoothed cross entropy of transformers' `LabelSmoother` (trainer_pt_utils.py):
/// with −log p = −log_softmax(logits),
///     loss = (1−ε) · mean_batch(−log p[label]) + ε · mean_batch(mean_classes(−log p))
/// i.e. ε is spread evenly over all classes (the true class included). `logits` is
/// [batch, classes] float, `labels` [batch] int64 in [0, classes). ε = 0 is the plain mean
/// cross entropy. Returns a scalar tensor that autograd can differentiate.
torch::Tensor label_smoothed_cross_entropy(const torch::Tensor& logits,
                                           const torch::Tensor& labels,
                                           double epsilon);

}  // namespace cohex::train
