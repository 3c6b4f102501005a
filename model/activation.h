#pragma once
// Hugging Face's activation functions by config name (transformers 4.27 activations.py ACT2FN).

#include <torch/torch.h>

#include <functional>
#include <string>

namespace cohex::model {

/// An elementwise activation.
using Activation = std::function<torch::Tensor(const torch::Tensor&)>;

/// The activation Hugging Face's ACT2FN[name] computes, with its exact formula: "gelu" is the
/// erf form (torch gelu), "gelu_new"/"gelu_accurate"/"gelu_fast"/"gelu_pytorch_tanh" the tanh
/// approximations, plus "gelu_python", "gelu_10", "quick_gelu", "relu", "relu2", "relu6",
/// "silu"/"swish", "mish", "sigmoid", "tanh", "linear", "laplace". An unknown name is a UserError
/// naming `where` (e.g. "config.json: hidden_act").
Activation make_activation(const std::string& name, const std::string& where);

}  // namespace cohex::model
