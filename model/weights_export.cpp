#include "model/weights_export.h"

#include <fmt/format.h>
#include <torch/nn/module.h>

#include <cctype>
#include <cstring>
#include <nlohmann/json.hpp>

#include "core/error.h"
#include "core/file_util.h"
#include "model/weights.h"

namespace cohex::model {
namespace fs = std::filesystem;

namespace {

uint64_t stored_bytes(const torch::Tensor& t) {
  // As written: floating tensors as float32, integer tensors as int64 (pytorch_bin.h).
  return static_cast<uint64_t>(t.numel()) * (t.is_floating_point() ? 4 : 8);
}

TensorMap to_map(const NamedTensors& tensors) {
  TensorMap m;
  for (const auto& [name, t] : tensors) m[name] = t;
  return m;
}

// Writes one kind of weight file (whole or sharded); `base` is "model.safetensors" or
// "pytorch_model.bin".
void write_kind(const fs::path& dir,
                const std::vector<NamedTensors>& shards,
                const std::string& base,
                std::vector<fs::path>* written) {
  const bool safetensors = base == "model.safetensors";
  auto write_one = [&](const fs::path& path, const NamedTensors& tensors) {
    if (safetensors) {
      write_safetensors(path, to_map(tensors), {{"format", "pt"}});
    } else {
      write_pytorch_bin(path, tensors);
    }
    written->push_back(path);
  };
  if (shards.size() == 1) {
    write_one(dir / base, shards[0]);
    return;
  }
  const std::string stem = safetensors ? "model" : "pytorch_model";
  const std::string ext = safetensors ? ".safetensors" : ".bin";
  nlohmann::json weight_map = nlohmann::json::object();
  uint64_t total = 0;
  for (size_t i = 0; i < shards.size(); ++i) {
    const std::string file = fmt::format("{}-{:05d}-of-{:05d}{}", stem, i + 1, shards.size(), ext);
    write_one(dir / file, shards[i]);
    for (const auto& [name, t] : shards[i]) {
      weight_map[name] = file;
      total += stored_bytes(t);
    }
  }
  // json.dumps(index, indent=2, sort_keys=True) + "\n", as save_pretrained writes it.
  const nlohmann::json index = {{"metadata", {{"total_size", total}}}, {"weight_map", weight_map}};
  const fs::path index_path = dir / (base + ".index.json");
  write_file_atomic(index_path, index.dump(2) + "\n");
  written->push_back(index_path);
}

}  // namespace

WeightsFormat parse_weights_format(const std::string& name) {
  if (name == "safetensors") return WeightsFormat::kSafetensors;
  if (name == "bin") return WeightsFormat::kBin;
  if (name == "both") return WeightsFormat::kBoth;
  if (name == "onnx") return WeightsFormat::kOnnx;
  if (name == "onnx-fp16") return WeightsFormat::kOnnxFp16;
  throw UserError("--format must be safetensors, bin, both, onnx or onnx-fp16, got \"" + name +
                  "\"");
}

uint64_t parse_shard_size(const std::string& size) {
  const std::string error =
      "--max-shard-size: expected an integer followed by a unit (e.g. 2GB, 500MB, 1GiB) or a "
      "number of bytes, got \"" +
      size + "\"";
  std::string upper;
  for (char c : size) upper += static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  struct Unit {
    const char* suffix;
    uint64_t bytes;
    bool decimal;  // GB/MB/KB: a lowercase final 'b' means bits
  };
  const Unit units[] = {{"GIB", 1ull << 30, false}, {"MIB", 1ull << 20, false},
                        {"KIB", 1ull << 10, false}, {"GB", 1000000000ull, true},
                        {"MB", 1000000ull, true},   {"KB", 1000ull, true}};
  std::string digits = size;
  uint64_t scale = 1;
  bool bits = false;
  for (const Unit& u : units) {
    const size_t n = std::strlen(u.suffix);
    if (upper.size() > n && upper.compare(upper.size() - n, n, u.suffix) == 0) {
      digits = size.substr(0, size.size() - n);
      scale = u.bytes;
      bits = u.decimal && size.back() == 'b';
      break;
    }
  }
  if (digits.empty() || digits.find_first_not_of("0123456789") != std::string::npos ||
      digits.size() > 12) {
    throw UserError(error);
  }
  const uint64_t bytes = std::stoull(digits) * scale / (bits ? 8 : 1);
  if (bytes == 0) throw UserError("--max-shard-size must be above 0 bytes, got \"" + size + "\"");
  return bytes;
}

NamedTensors ordered_state_dict(const torch::nn::Module& module) {
  NamedTensors out;
  auto own = [&](const torch::nn::Module& m, const std::string& prefix) {
    for (const auto& p : m.named_parameters(/*recurse=*/false)) {
      out.emplace_back(prefix + p.key(), p.value().detach());
    }
    for (const auto& b : m.named_buffers(/*recurse=*/false)) {
      out.emplace_back(prefix + b.key(), b.value().detach());
    }
  };
  // The module itself first (include_self would need it held by a shared_ptr), then the others
  // in pre-order, which named_modules gives.
  own(module, "");
  for (const auto& m : module.named_modules(/*name_prefix=*/"", /*include_self=*/false)) {
    own(*m.value(), m.key() + ".");
  }
  return out;
}

std::vector<NamedTensors> shard_tensors(const NamedTensors& tensors, uint64_t max_bytes) {
  std::vector<NamedTensors> shards(1);
  uint64_t current = 0;
  for (const auto& [name, t] : tensors) {
    const uint64_t bytes = stored_bytes(t);
    if (max_bytes > 0 && !shards.back().empty() && current + bytes > max_bytes) {
      shards.emplace_back();
      current = 0;
    }
    shards.back().emplace_back(name, t);
    current += bytes;
  }
  return shards;
}

std::vector<fs::path> write_weights(const fs::path& dir,
                                    const NamedTensors& tensors,
                                    WeightsFormat format,
                                    uint64_t max_shard_bytes) {
  const std::vector<NamedTensors> shards = shard_tensors(tensors, max_shard_bytes);
  std::vector<fs::path> written;
  // The ONNX graph is built from the model, not from its tensors: write_onnx.
  if (format == WeightsFormat::kOnnx || format == WeightsFormat::kOnnxFp16) return written;
  if (format != WeightsFormat::kBin) write_kind(dir, shards, "model.safetensors", &written);
  if (format != WeightsFormat::kSafetensors) write_kind(dir, shards, "pytorch_model.bin", &written);
  return written;
}

}  // namespace cohex::model
