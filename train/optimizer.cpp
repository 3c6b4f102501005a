#include "train/optimizer.h"

#include <ATen/Parallel.h>
#include <fmt/format.h>
#include <torch/nn/utils/clip_grad.h>

#include <cmath>
#include <limits>
#include <set>

#include "core/error.h"

namespace cohex::train {

namespace {

// Whether a submodule is a LayerNorm in the sense of transformers' ALL_LAYERNORM_LAYERS
// ([nn.LayerNorm]). Hugging Face's encoders register every nn.LayerNorm under a name containing
// "LayerNorm" (embeddings.LayerNorm, attention.output.LayerNorm, encoder.LayerNorm, ...), so the
// name is an equivalent test for modules that implement LayerNorm by hand.
bool is_layer_norm(const std::string& module_name, const torch::nn::Module& module) {
  if (dynamic_cast<const torch::nn::LayerNormImpl*>(&module) != nullptr) return true;
  auto dot = module_name.rfind('.');
  std::string last = dot == std::string::npos ? module_name : module_name.substr(dot + 1);
  return last.find("LayerNorm") != std::string::npos;
}

}  // namespace

std::vector<NamedParameter> named_parameters_for_decay(torch::nn::Module& module) {
  // transformers' get_parameter_names recurses into children and drops every parameter that
  // lives (at any depth) inside a forbidden module type; a module's own parameters are kept.
  std::set<std::string> in_layer_norm;
  for (const auto& item : module.named_modules(/*name_prefix=*/"", /*include_self=*/false)) {
    if (!is_layer_norm(item.key(), *item.value())) continue;
    for (const auto& p : item.value()->named_parameters(/*recurse=*/true)) {
      in_layer_norm.insert(item.key() + "." + p.key());
    }
  }
  std::vector<NamedParameter> out;
  for (const auto& p : module.named_parameters(/*recurse=*/true)) {
    if (!p.value().requires_grad()) continue;
    NamedParameter np;
    np.name = p.key();
    np.tensor = p.value();
    np.decay = in_layer_norm.count(p.key()) == 0 && p.key().find("bias") == std::string::npos;
    out.push_back(std::move(np));
  }
  return out;
}

AdamW::AdamW(std::vector<NamedParameter> params, AdamWOptions options)
    : params_(std::move(params)), moments_(params_.size()), options_(options) {}

void AdamW::zero_grad() {
  for (auto& p : params_) {
    if (p.tensor.grad().defined()) p.tensor.mutable_grad() = torch::Tensor();
  }
}

void AdamW::step(double lr) {
  torch::NoGradGuard no_grad;
  const double beta1 = options_.beta1;
  const double beta2 = options_.beta2;
  for (size_t i = 0; i < params_.size(); ++i) {
    torch::Tensor& p = params_[i].tensor;
    const torch::Tensor& grad = p.grad();
    if (!grad.defined()) continue;
    Moments& m = moments_[i];
    if (!m.exp_avg.defined()) {
      m.exp_avg = torch::zeros_like(p);
      m.exp_avg_sq = torch::zeros_like(p);
    }
    m.step += 1;
    double step_size = lr;
    if (options_.correct_bias) {
      const double bias_correction1 = 1.0 - std::pow(beta1, static_cast<double>(m.step));
      const double bias_correction2 = 1.0 - std::pow(beta2, static_cast<double>(m.step));
      step_size = step_size * std::sqrt(bias_correction2) / bias_correction1;
    }
    const double decay = params_[i].decay ? options_.weight_decay : 0.0;
    if (fused_update(p, grad, m, step_size, lr * decay)) continue;
    // The same in-place operations, in the same order, as transformers 4.28 AdamW.step.
    m.exp_avg.mul_(beta1).add_(grad, /*alpha=*/1.0 - beta1);
    m.exp_avg_sq.mul_(beta2).addcmul_(grad, grad, /*value=*/1.0 - beta2);
    torch::Tensor denom = m.exp_avg_sq.sqrt().add_(options_.eps);
    p.addcdiv_(m.exp_avg, denom, /*value=*/-step_size);
    if (decay > 0.0) p.add_(p, /*alpha=*/-lr * decay);
  }
}

bool AdamW::fused_update(torch::Tensor& p,
                         const torch::Tensor& grad,
                         Moments& m,
                         double step_size,
                         double lr_decay) const {
  // One pass over p, g, m and v instead of the reference's eight kernels and its temporary
  // sqrt(v) + ε tensor (as large as the parameter: 393 MB for DeBERTa-v3-base's embeddings).
  // Each element sees the reference's float32 operations in its order — m·β1 + (1−β1)·g,
  // v·β2 + ((1−β2)·g)·g, sqrt(v) + ε, p + (−step_size)·(m / denom), then p + (−lr·wd)·p — so
  // results agree with it to float rounding (a vectorised kernel may fuse a multiply-add).
  const auto f32 = torch::kFloat32;
  if (p.scalar_type() != f32 || grad.scalar_type() != f32 || !p.is_contiguous() ||
      !grad.is_contiguous() || !m.exp_avg.is_contiguous() || !m.exp_avg_sq.is_contiguous() ||
      p.device().type() != torch::kCPU || grad.sizes() != p.sizes()) {
    return false;
  }
  float* param = p.data_ptr<float>();
  const float* g = grad.data_ptr<float>();
  float* avg = m.exp_avg.data_ptr<float>();
  float* avg_sq = m.exp_avg_sq.data_ptr<float>();
  const auto beta1 = static_cast<float>(options_.beta1);
  const auto one_minus_beta1 = static_cast<float>(1.0 - options_.beta1);
  const auto beta2 = static_cast<float>(options_.beta2);
  const auto one_minus_beta2 = static_cast<float>(1.0 - options_.beta2);
  const auto eps = static_cast<float>(options_.eps);
  const auto neg_step = static_cast<float>(-step_size);
  const auto neg_decay = static_cast<float>(-lr_decay);
  const bool decays = lr_decay > 0.0;
  at::parallel_for(0, p.numel(), /*grain_size=*/1 << 16, [&](int64_t begin, int64_t end) {
    for (int64_t k = begin; k < end; ++k) {
      const float gk = g[k];
      const float a = avg[k] * beta1 + one_minus_beta1 * gk;
      const float b = avg_sq[k] * beta2 + one_minus_beta2 * gk * gk;
      avg[k] = a;
      avg_sq[k] = b;
      float x = param[k] + neg_step * (a / (std::sqrt(b) + eps));
      if (decays) x = x + neg_decay * x;
      param[k] = x;
    }
  });
  return true;
}

model::TensorMap AdamW::state() const {
  model::TensorMap out;
  for (size_t i = 0; i < params_.size(); ++i) {
    const Moments& m = moments_[i];
    if (!m.exp_avg.defined()) continue;
    const std::string& name = params_[i].name;
    out["exp_avg." + name] = m.exp_avg.detach().clone();
    out["exp_avg_sq." + name] = m.exp_avg_sq.detach().clone();
    out["step." + name] = torch::tensor({static_cast<int64_t>(m.step)}, torch::kInt64);
  }
  return out;
}

void AdamW::load_state(const model::TensorMap& state, const std::string& source) {
  std::set<std::string> used;
  std::vector<Moments> loaded(params_.size());
  for (size_t i = 0; i < params_.size(); ++i) {
    const std::string& name = params_[i].name;
    auto step_it = state.find("step." + name);
    if (step_it == state.end()) continue;  // the parameter had not taken a step yet
    auto avg_it = state.find("exp_avg." + name);
    auto sq_it = state.find("exp_avg_sq." + name);
    if (avg_it == state.end() || sq_it == state.end()) {
      throw UserError(fmt::format("{}: optimiser state of \"{}\" is incomplete", source, name));
    }
    for (const auto* it : {&avg_it, &sq_it}) {
      if ((*it)->second.sizes() != params_[i].tensor.sizes()) {
        throw UserError(fmt::format("{}: optimiser tensor \"{}\" does not match the model's shape",
                                    source, (*it)->first));
      }
    }
    loaded[i].exp_avg = avg_it->second.to(params_[i].tensor.options()).clone();
    loaded[i].exp_avg_sq = sq_it->second.to(params_[i].tensor.options()).clone();
    loaded[i].step = step_it->second.to(torch::kInt64).item<int64_t>();
    used.insert(step_it->first);
    used.insert(avg_it->first);
    used.insert(sq_it->first);
  }
  for (const auto& kv : state) {
    if (!used.count(kv.first)) {
      throw UserError(fmt::format("{}: optimiser tensor \"{}\" belongs to no model parameter",
                                  source, kv.first));
    }
  }
  moments_ = std::move(loaded);
}

double LrSchedule::rate(long long step) const {
  const double s = static_cast<double>(step);
  const double warmup = static_cast<double>(warmup_steps);
  auto factor = [&]() -> double {
    if (kind == ScheduleKind::kConstant) return 1.0;
    if (step < warmup_steps) return s / std::max(1.0, warmup);
    const double span = static_cast<double>(std::max<long long>(1, total_steps - warmup_steps));
    switch (kind) {
      case ScheduleKind::kConstant:
      case ScheduleKind::kConstantWithWarmup:
        return 1.0;
      case ScheduleKind::kLinear:
        return std::max(0.0, static_cast<double>(total_steps - step) / span);
      case ScheduleKind::kCosine:
        break;
    }
    const double progress = (s - warmup) / span;
    return std::max(0.0, 0.5 * (1.0 + std::cos(M_PI * 0.5 * 2.0 * progress)));
  };
  return base_lr * factor();
}

double clip_grad_norm(const std::vector<NamedParameter>& params, double max_norm) {
  std::vector<torch::Tensor> tensors;
  tensors.reserve(params.size());
  for (const auto& p : params) tensors.push_back(p.tensor);
  // No clipping (max_norm <= 0) as an infinite threshold: the coefficient clamps to 1 and the
  // multiplication by 1 leaves every gradient bit for bit as it was.
  const double threshold = max_norm > 0.0 ? max_norm : std::numeric_limits<double>::infinity();
  return torch::nn::utils::clip_grad_norm_(tensors, threshold);
}

torch::Tensor label_smoothed_cross_entropy(const torch::Tensor& logits,
                                           const torch::Tensor& labels,
                                           double epsilon) {
  TORCH_CHECK(logits.dim() == 2 && labels.dim() == 1 && logits.size(0) == labels.size(0),
              "label_smoothed_cross_entropy: expected logits [batch, classes] and labels [batch]");
  // −log p, [batch, classes]
  torch::Tensor neg_log_probs = -torch::log_softmax(logits, /*dim=*/-1);
  torch::Tensor index = labels.unsqueeze(-1);                   // [batch, 1]
  torch::Tensor nll = neg_log_probs.gather(/*dim=*/-1, index);  // [batch, 1]
  torch::Tensor smoothed =
      neg_log_probs.sum(/*dim=*/{-1}, /*keepdim=*/true, torch::kFloat32);  // [batch, 1]
  const double n = static_cast<double>(labels.size(0));
  const double classes = static_cast<double>(logits.size(1));
  torch::Tensor nll_loss = nll.sum() / n;
  torch::Tensor smoothed_loss = smoothed.sum() / (n * classes);
  return (1.0 - epsilon) * nll_loss + epsilon * smoothed_loss;
}

}  // namespace cohex::train
