// Fuzz target: pytorch_model.bin (a zip holding a pickle), through read_pytorch_bin, cohex's own
// weights-only reader. Invariant: a UserError naming the file, or tensors each of which has no
// more elements than the file has bytes (nothing is built from thin air: a tensor view may not
// reach past its storage, nor repeat it).

#include "fuzz/fuzz_util.h"
#include "model/weights.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace cohex;
  const auto path = fuzz::write_input("pytorch_model.bin", data, size);
  fuzz::accepted(path.string(), [&] {
    for (const auto& [name, tensor] : model::read_pytorch_bin(path)) {
      fuzz::check(tensor.defined() && tensor.is_contiguous(), name + ": not a contiguous tensor");
      fuzz::check(static_cast<uint64_t>(tensor.numel()) <= size,
                  name + ": more elements than the file has bytes");
    }
  });
  return 0;
}
