#pragma once
// The Linear layer of the encoders: torch::nn::Linear (the same "weight" and "bias"
// parameters, initialisation and float32 forward) that can also run int8 dynamic-quantized for
// inference (model/quantize.h).

#include <ATen/core/ivalue.h>
#include <torch/torch.h>

namespace cohex::model {

/// torch::nn::LinearImpl with an optional int8 form. Until set_int8 is called it is exactly
/// torch::nn::Linear (forward is its forward); code that looks for torch::nn::LinearImpl (the
/// weight init, ONNX export) finds it, since it derives from it.
class LinearImpl : public torch::nn::LinearImpl {
 public:
  using torch::nn::LinearImpl::LinearImpl;

  /// x [..., in] → [..., out] float32: x · weightᵀ + bias. With int8 weights set, LibTorch's
  /// quantized::linear_dynamic: x is quantized to uint8 per call from its own min and max (one
  /// scale for the whole tensor, i.e. per batch), multiplied with the int8 weights in int32 and
  /// rescaled to float32, the float32 bias added (7 of the 8 bits for x where the engine's
  /// kernels could saturate: FBGEMM, and oneDNN on a CPU without AVX512-VNNI). The int8 form is
  /// inference only: it has no gradient, so calling it in train() mode is an error.
  torch::Tensor forward(const torch::Tensor& x);

  /// Makes forward use `packed`, the LinearPackedParamsBase that quantized::linear_prepack
  /// returned for this layer's weight and bias; a None IValue goes back to float32.
  void set_int8(c10::IValue packed);

  /// Whether forward runs int8.
  bool is_int8() const { return !packed_.isNone(); }

 private:
  c10::IValue packed_;  // quantized::linear_prepack's result; None = float32
};

TORCH_MODULE(Linear);

}  // namespace cohex::model
