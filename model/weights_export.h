#pragma once
// Writing a model's weights in the forms Transformers reads: model.safetensors,
// pytorch_model.bin (model/pytorch_bin.h) or both, whole or sharded with an index, as
// `save_pretrained(..., max_shard_size=...)` of Transformers 4.27 names and splits them.

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "model/pytorch_bin.h"

namespace torch::nn {
class Module;
}

namespace cohex::model {

/// Which weight files an export holds.
enum class WeightsFormat {
  kSafetensors,  // model.safetensors (Transformers >= 4.2x with the safetensors package)
  kBin,          // pytorch_model.bin (every Transformers 4.x, torch.load(weights_only=True))
  kBoth,         // both, so that either kind of reader finds its file
  kOnnx,         // model.onnx (model/onnx_export.h) instead of PyTorch weight files
  kOnnxFp16,     // model.onnx with float16 weights (OnnxExportOptions::fp16_weights)
};

/// "safetensors", "bin", "both", "onnx" or "onnx-fp16"; anything else is a UserError listing them.
WeightsFormat parse_weights_format(const std::string& name);

/// Transformers' convert_file_size_to_int: "2GB" = 2e9 bytes, "500MB", "10KB", "1GiB" = 2^30,
/// "MiB", "KiB"; a lowercase final "b" means bits ("8Gb" = 1e9 bytes); a bare integer is bytes.
/// UserError on anything else or on 0.
uint64_t parse_shard_size(const std::string& size);

/// The tensors in the order PyTorch's Module.state_dict() lists them: modules in pre-order, each
/// module's own parameters, then its own buffers (the order save_pretrained writes).
NamedTensors ordered_state_dict(const torch::nn::Module& module);

/// Transformers 4.27's shard_checkpoint: tensors in order, a new shard whenever the next tensor
/// would take the current one above `max_bytes` (tensor bytes at their stored dtype); a tensor
/// larger than `max_bytes` gets a shard of its own (no empty shard is made).
std::vector<NamedTensors> shard_tensors(const NamedTensors& tensors, uint64_t max_bytes);

/// Writes `tensors` into `dir` as `format`: model.safetensors and/or pytorch_model.bin, or, when
/// they exceed `max_shard_bytes` (0 = never shard), model-0000k-of-0000n.safetensors /
/// pytorch_model-0000k-of-0000n.bin with model.safetensors.index.json /
/// pytorch_model.bin.index.json ({"metadata": {"total_size"}, "weight_map"}, keys sorted, as
/// Transformers writes it). Returns the files written (index files included). kOnnx and kOnnxFp16
/// write no weight file here: the ONNX graph is built from the model itself (write_onnx).
std::vector<std::filesystem::path> write_weights(const std::filesystem::path& dir,
                                                 const NamedTensors& tensors,
                                                 WeightsFormat format,
                                                 uint64_t max_shard_bytes);

}  // namespace cohex::model
