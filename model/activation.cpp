#include "model/activation.h"

#include <cmath>

#include "core/error.h"

namespace cohex::model {
namespace F = torch::nn::functional;

Activation make_activation(const std::string& name, const std::string& where) {
  // The formulas of transformers 4.27 activations.py, class by class.
  const double sqrt_2_over_pi = std::sqrt(2.0 / M_PI);
  if (name == "gelu" || name == "gelu_python") {
    // GELUActivation: nn.functional.gelu (erf); gelu_python is the same function in Python.
    return [](const torch::Tensor& x) { return torch::gelu(x); };
  }
  if (name == "gelu_new") {
    return [sqrt_2_over_pi](const torch::Tensor& x) {
      return 0.5 * x * (1.0 + torch::tanh(sqrt_2_over_pi * (x + 0.044715 * torch::pow(x, 3.0))));
    };
  }
  if (name == "gelu_accurate") {
    return [sqrt_2_over_pi](const torch::Tensor& x) {
      return 0.5 * x * (1 + torch::tanh(sqrt_2_over_pi * (x + 0.044715 * torch::pow(x, 3))));
    };
  }
  if (name == "gelu_fast") {
    return [](const torch::Tensor& x) {
      return 0.5 * x * (1.0 + torch::tanh(x * 0.7978845608 * (1.0 + 0.044715 * x * x)));
    };
  }
  if (name == "gelu_pytorch_tanh") {
    return [](const torch::Tensor& x) { return torch::gelu(x, "tanh"); };
  }
  if (name == "gelu_10") {
    return [](const torch::Tensor& x) { return torch::clip(torch::gelu(x), -10, 10); };
  }
  if (name == "quick_gelu") {
    return [](const torch::Tensor& x) { return x * torch::sigmoid(1.702 * x); };
  }
  if (name == "relu") return [](const torch::Tensor& x) { return torch::relu(x); };
  if (name == "relu2") {
    return [](const torch::Tensor& x) { return torch::square(torch::relu(x)); };
  }
  if (name == "relu6") return [](const torch::Tensor& x) { return F::relu6(x); };
  if (name == "silu" || name == "swish") {
    return [](const torch::Tensor& x) { return F::silu(x); };
  }
  if (name == "mish") return [](const torch::Tensor& x) { return F::mish(x); };
  if (name == "sigmoid") return [](const torch::Tensor& x) { return torch::sigmoid(x); };
  if (name == "tanh") return [](const torch::Tensor& x) { return torch::tanh(x); };
  if (name == "linear") return [](const torch::Tensor& x) { return x; };
  if (name == "laplace") {
    // LaplaceActivation(mu=0.707107, sigma=0.282095).
    return [](const torch::Tensor& x) {
      return 0.5 * (1.0 + torch::erf((x - 0.707107) / (0.282095 * std::sqrt(2.0))));
    };
  }
  throw UserError(where + ": unsupported activation \"" + name +
                  "\" (expected one of gelu, gelu_new, gelu_fast, gelu_accurate, "
                  "gelu_pytorch_tanh, gelu_python, gelu_10, quick_gelu, relu, relu2, relu6, "
                  "silu, swish, mish, sigmoid, tanh, linear, laplace)");
}

}  // namespace cohex::model
