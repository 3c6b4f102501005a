#pragma once
// bf16 autocast of the matmuls on the CPU: what Hugging Face's `bf16=True` does on a
// CPU (torch.cpu.amp.autocast(dtype=torch.bfloat16)).

#include <c10/core/ScalarType.h>

namespace cohex::model {

/// While alive (and `enabled`), LibTorch's CPU autocast runs the ops on its lower-precision list
/// (linear, matmul, bmm, addmm, conv, ...) in bfloat16 — on CPUs with AVX512-BF16 through
/// oneDNN's bf16 kernels — and everything else as before; parameters stay float32. Outputs of
/// those ops are bfloat16, so callers convert logits with .to(kFloat32) before a loss.
/// Nests; the outermost guard clears autocast's weight-cast cache on exit. Not enabled = no-op.
class Bf16Autocast {
 public:
  explicit Bf16Autocast(bool enabled);
  ~Bf16Autocast();
  Bf16Autocast(const Bf16Autocast&) = delete;
  Bf16Autocast& operator=(const Bf16Autocast&) = delete;

 private:
  bool enabled_;
  bool previous_enabled_ = false;
  c10::ScalarType previous_dtype_ = c10::ScalarType::BFloat16;
};

}  // namespace cohex::model
