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

// Whether activations must use 7 of uint8's 8 bits: x86 int8 kernels without VNNI multiply
// uint8 by int8 into saturating int16 pairs (vpmaddubsw), which the full range can overflow.
// FBGEMM always asks for it; oneDNN needs it only where the CPU lacks VNNI (PyTorch warns of
// accuracy issues for oneDNN with the full range there); QNNPACK's kernels do not saturate.
bool reduced_activation_range(at::QEngine engine) {
  if (engine == at::QEngine::FBGEMM) return true;
#if defined(__x86_64__) || defined(__i386__)
  if (engine == at::QEngine::ONEDNN) {
    // AVX-VNNI alone (no AVX512) is not named: the compiler's builtin does not know it, and the
    // reduced range is the safe side.
    static const bool vnni = __builtin_cpu_supports("avx512vnni");
    return !vnni;
  }
#endif
  return false;
}

}  // namespace

torch::Tensor LinearImpl::forward(const torch::Tensor& x) {
  if (packed_.isNone()) return torch::nn::LinearImpl::forward(x);
  if (is_training()) {
    throw std::logic_error("an int8 Linear layer runs inference only; call eval() first");
  }
  torch::jit::Stack stack{x, packed_, reduced_activation_range(at::globalContext().qEngine())};
  linear_dynamic_op().callBoxed(&stack);
  return stack.back().toTensor();
}

void LinearImpl::set_int8(c10::IValue packed) { packed_ = std::move(packed); }

}  // namespace cohex::model
