#pragma once
// Reading and writing Hugging Face weight files, and strict loading by scoped name.

#include <torch/torch.h>

#include <filesystem>
#include <map>
#include <string>
#include <vector>

namespace cohex::model {

/// Tensors by Hugging Face state-dict key, in key order.
using TensorMap = std::map<std::string, torch::Tensor>;

/// Reads a `model.safetensors` file with full bounds checks: the 8-byte header length lies
/// within the file, the header is valid JSON, every tensor's data_offsets are in range, ordered
/// and non-overlapping, byte length equals product(shape) × dtype size, dtype is one of F32, F16,
/// BF16 (converted to F32), F64, I64, I32 (kept). Any violation throws UserError naming the file
/// and the tensor.
TensorMap read_safetensors(const std::filesystem::path& path);

/// Writes tensors as `model.safetensors` (F32 for floating tensors, little-endian, keys
/// sorted, optional string metadata under "__metadata__"), atomically.
void write_safetensors(const std::filesystem::path& path,
                       const TensorMap& tensors,
                       const std::map<std::string, std::string>& metadata = {});

/// Reads a PyTorch zip-format `pytorch_model.bin` with cohex's weights-only reader
/// (parse_pytorch_bin: nothing in the file is executed, every offset is bounds-checked);
/// floating tensors are converted to F32. Errors throw UserError naming the file.
TensorMap read_pytorch_bin(const std::filesystem::path& path);

/// The weights file of a Hugging Face model folder, in Transformers' order of preference:
/// model.safetensors, model.safetensors.index.json, pytorch_model.bin,
/// pytorch_model.bin.index.json. UserError if there is none.
std::filesystem::path weights_file(const std::filesystem::path& dir);

/// Reads a sharded checkpoint from its index (`*.safetensors.index.json` or
/// `*.bin.index.json`, Transformers' format: {"metadata": ..., "weight_map": {name: shard}}),
/// each shard with the bounds-checked readers above. A missing shard, a shard name that is not a
/// file beside the index, a tensor a shard holds that the index does not list for it (which
/// covers a tensor in two shards) and a listed tensor its shard does not hold are UserErrors
/// naming the file.
TensorMap read_sharded_weights(const std::filesystem::path& index);

/// The weights of a Hugging Face model folder (weights_file), float16 and bfloat16 tensors
/// upcast to float32.
TensorMap read_model_weights(const std::filesystem::path& dir);

/// What load_weights found.
struct LoadReport {
  std::vector<std::string> missing;     // module parameters absent from the file (initialised)
  std::vector<std::string> unexpected;  // file tensors the module has no parameter for (ignored)
};

/// Copies `weights` into `module`'s parameters and buffers by name (named_parameters keys).
/// A shape mismatch throws UserError naming `source` and the tensor with both shapes. Missing
/// parameters are initialised as Hugging Face does (weights normal(0, init_std), biases zero,
/// LayerNorm weight one) and listed; unexpected tensors are listed and ignored. The caller
/// prints the report (see log_load_report).
LoadReport load_weights(torch::nn::Module& module,
                        const TensorMap& weights,
                        const std::string& source,
                        double init_std);

/// Prints one warning line each for missing and unexpected keys (nothing if none).
void log_load_report(const LoadReport& report, const std::string& source);

/// The module's parameters (and persistent buffers) as a TensorMap, for saving.
TensorMap state_dict(const torch::nn::Module& module);

}  // namespace cohex::model
