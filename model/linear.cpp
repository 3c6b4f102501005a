#include "model/linear.h"

#include <ATen/core/dispatch/Dispatcher.h>

#include <stdexcept>

namespace cohex::model {

namespace {

// quantized::linear_dynamic(Tensor X, LinearPackedParamsBase W_prepack, bool reduce_range=False)
// -> Tensor, called boxed so that the packed parameters' C++ type (a LibTorch-internal header)
// is not needed here.
const c10::OperatorHandle& linear_dynamic_op() {
  static const c10::OperatorHandle op =
      c10::Dispatcher::singleton().findSchemaOrThrow("quantized::linear_dynamic", "");
  return op;
}

}  // namespace

torch::Tensor LinearImpl::forward(const torch::Tensor& x) {
  if (packed_.isNone()) return torch::nn::LinearImpl::forward(x);
  if (is_training()) {
    throw std::logic_error("an int8 Linear layer runs inference only; call eval() first");
  }
  // reduce_range = false: oneDNN and QNNPACK use the whole uint8 range for activations (FBGEMM's
  // 7-bit range avoids an overflow of its AVX2 kernels; it is passed for it).
  const bool reduce_range = at::globalContext().qEngine() == at::QEngine::FBGEMM;
  torch::jit::Stack stack{x, packed_, reduce_range};
  linear_dynamic_op().callBoxed(&stack);
  return stack.back().toTensor();
}

void LinearImpl::set_int8(c10::IValue packed) { packed_ = std::move(packed); }

}  // namespace cohex::model
