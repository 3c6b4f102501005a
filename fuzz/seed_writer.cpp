// The binary seed inputs of the weight-file targets, written by cohex's own writers (the seed
// corpora hold no third-party checkpoint): `fuzz_replay --write-seeds fuzz/corpus`.

#include <torch/torch.h>

#include <filesystem>

#include "core/file_util.h"
#include "model/pytorch_bin.h"
#include "model/weights.h"

namespace cohex::fuzz {
namespace fs = std::filesystem;

void write_seeds(const fs::path& dir) {
  // Small tensors of the dtypes the readers convert or keep, shared and odd-sized shapes.
  const model::TensorMap tensors = {
      {"bias", torch::tensor({0.5f, -1.0f})},
      {"embeddings.position_ids", torch::arange(3, torch::kInt64).unsqueeze(0)},
      {"weight", torch::tensor({{1.0f, 2.0f, 3.0f}, {4.0f, 5.0f, 6.0f}})},
      {"empty", torch::zeros({0, 2})}};
  model::write_safetensors(dir / "safetensors" / "two-tensors.safetensors",
                           {{"w", torch::tensor({1.0f, 2.0f})}});
  model::write_safetensors(dir / "safetensors" / "four-tensors.safetensors", tensors,
                           {{"format", "pt"}});
  model::NamedTensors named(tensors.begin(), tensors.end());
  model::write_pytorch_bin(dir / "pytorch_bin" / "four-tensors.bin", named);
  model::write_pytorch_bin(dir / "pytorch_bin" / "one-tensor.bin", {{"w", torch::tensor({7.0f})}});
}

}  // namespace cohex::fuzz
