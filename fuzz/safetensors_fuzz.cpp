// Fuzz target: model.safetensors, through read_safetensors (what every model load uses).
// Invariant: a UserError naming the file, or tensors whose bytes all lie inside the file.

#include "fuzz/fuzz_util.h"
#include "model/weights.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace cohex;
  const auto path = fuzz::write_input("model.safetensors", data, size);
  fuzz::accepted(path.string(), [&] {
    // Tensors do not overlap and every element takes at least one byte of the file.
    uint64_t elements = 0;
    for (const auto& [name, tensor] : model::read_safetensors(path)) {
      fuzz::check(tensor.defined() && tensor.is_contiguous(), name + ": not a contiguous tensor");
      elements += static_cast<uint64_t>(tensor.numel());
      fuzz::check(elements <= size, name + ": the tensors hold more elements than the file bytes");
    }
  });
  return 0;
}
