#include "model/weights.h"

#include <fmt/format.h>

#include <algorithm>
#include <cstring>
#include <limits>
#include <nlohmann/json.hpp>
#include <set>

#include "core/error.h"
#include "core/file_util.h"
#include "core/json_fields.h"
#include "model/pytorch_bin.h"

namespace cohex::model {
namespace fs = std::filesystem;

namespace {

struct DtypeInfo {
  const char* name;
  torch::ScalarType type;
  size_t size;
};

// The safetensors dtypes cohex reads (https://github.com/huggingface/safetensors, format spec).
constexpr DtypeInfo kDtypes[] = {{"F32", torch::kFloat32, 4},   {"F16", torch::kFloat16, 2},
                                 {"BF16", torch::kBFloat16, 2}, {"F64", torch::kFloat64, 8},
                                 {"I64", torch::kInt64, 8},     {"I32", torch::kInt32, 4},
                                 {"I16", torch::kInt16, 2},     {"I8", torch::kInt8, 1},
                                 {"U8", torch::kUInt8, 1},      {"BOOL", torch::kBool, 1}};

const DtypeInfo* find_dtype(const std::string& name) {
  for (const auto& d : kDtypes) {
    if (name == d.name) return &d;
  }
  return nullptr;
}

const DtypeInfo* find_dtype(torch::ScalarType type) {
  for (const auto& d : kDtypes) {
    if (type == d.type) return &d;
  }
  return nullptr;
}

std::string shape_string(at::IntArrayRef shape) {
  std::string s = "[";
  for (size_t i = 0; i < shape.size(); ++i) s += (i ? ", " : "") + std::to_string(shape[i]);
  return s + "]";
}

// Floating tensors are computed in F32; integer tensors are kept as they are.
torch::Tensor to_compute_dtype(const torch::Tensor& t) {
  if (t.is_floating_point() && t.scalar_type() != torch::kFloat32) return t.to(torch::kFloat32);
  return t;
}

}  // namespace

TensorMap read_safetensors(const fs::path& path) {
  const std::string file = read_file(path);
  const std::string where = path.string();
  if (file.size() < 8) {
    throw UserError(where + ": truncated safetensors file (" + std::to_string(file.size()) +
                    " bytes, need at least the 8-byte header length)");
  }
  uint64_t header_len = 0;
  for (int i = 7; i >= 0; --i) header_len = (header_len << 8) | static_cast<unsigned char>(file[i]);
  if (header_len > file.size() - 8) {
    throw UserError(fmt::format("{}: header length {} runs past the end of the file ({} bytes)",
                                where, header_len, file.size()));
  }
  nlohmann::json header;
  try {
    header = nlohmann::json::parse(file.substr(8, header_len));
  } catch (const nlohmann::json::exception& e) {
    throw UserError(where + ": safetensors header is not valid JSON (" + e.what() + ")");
  }
  if (!header.is_object()) throw UserError(where + ": safetensors header is not a JSON object");
  const size_t data_start = 8 + header_len;
  const uint64_t data_len = file.size() - data_start;

  struct Entry {
    std::string name;
    const DtypeInfo* dtype;
    std::vector<int64_t> shape;
    uint64_t begin, end;
  };
  std::vector<Entry> entries;
  for (auto it = header.begin(); it != header.end(); ++it) {
    if (it.key() == "__metadata__") continue;
    const std::string tw = where + ": tensor \"" + it.key() + "\"";
    const auto& info = it.value();
    if (!info.is_object() || !info.contains("dtype") || !info.contains("shape") ||
        !info.contains("data_offsets")) {
      throw UserError(tw + ": expected {dtype, shape, data_offsets}");
    }
    if (!info["dtype"].is_string()) throw UserError(tw + ": dtype must be a string");
    const DtypeInfo* dtype = find_dtype(info["dtype"].get<std::string>());
    if (!dtype) throw UserError(tw + ": unsupported dtype " + info["dtype"].dump());
    Entry e{it.key(), dtype, {}, 0, 0};
    uint64_t numel = 1;
    if (!info["shape"].is_array()) throw UserError(tw + ": shape must be an array");
    for (const auto& d : info["shape"]) {
      if (!d.is_number_unsigned()) throw UserError(tw + ": shape entries must be non-negative");
      // A dimension or an element count beyond 64 bits would wrap (to a small size that the
      // data_offsets check below then accepts; fuzz/regressions/safetensors/).
      const uint64_t dim = d.get<uint64_t>();
      if (dim > static_cast<uint64_t>(std::numeric_limits<int64_t>::max()) ||
          __builtin_mul_overflow(numel, dim, &numel)) {
        throw UserError(tw + ": shape " + info["shape"].dump() + " has too many elements");
      }
      e.shape.push_back(static_cast<int64_t>(dim));
    }
    const auto& off = info["data_offsets"];
    if (!off.is_array() || off.size() != 2 || !off[0].is_number_unsigned() ||
        !off[1].is_number_unsigned()) {
      throw UserError(tw + ": data_offsets must be two non-negative integers");
    }
    e.begin = off[0].get<uint64_t>();
    e.end = off[1].get<uint64_t>();
    if (e.begin > e.end || e.end > data_len) {
      throw UserError(fmt::format("{}: data_offsets [{}, {}] out of range (data is {} bytes)", tw,
                                  e.begin, e.end, data_len));
    }
    if (numel > data_len / dtype->size || e.end - e.begin != numel * dtype->size) {
      throw UserError(
          fmt::format("{}: {} bytes for shape {} of {} (expected {} = {} elements x {} bytes)", tw,
                      e.end - e.begin, shape_string(e.shape), dtype->name, numel * dtype->size,
                      numel, dtype->size));
    }
    entries.push_back(std::move(e));
  }
  std::sort(entries.begin(), entries.end(),
            [](const Entry& a, const Entry& b) { return a.begin < b.begin; });
  for (size_t i = 1; i < entries.size(); ++i) {
    if (entries[i].begin < entries[i - 1].end) {
      throw UserError(where + ": tensor \"" + entries[i].name + "\" overlaps tensor \"" +
                      entries[i - 1].name + "\"");
    }
  }
  TensorMap out;
  for (const auto& e : entries) {
    // Copy into fresh, aligned storage (offsets in the file need not be aligned).
    torch::Tensor t = torch::empty(e.shape, torch::TensorOptions().dtype(e.dtype->type));
    if (e.end > e.begin)
      std::memcpy(t.data_ptr(), file.data() + data_start + e.begin, e.end - e.begin);
    out[e.name] = to_compute_dtype(t);
  }
  return out;
}

void write_safetensors(const fs::path& path,
                       const TensorMap& tensors,
                       const std::map<std::string, std::string>& metadata) {
  nlohmann::ordered_json header;
  if (!metadata.empty()) header["__metadata__"] = metadata;
  std::vector<torch::Tensor> data;
  uint64_t offset = 0;
  for (const auto& [name, tensor] : tensors) {
    torch::Tensor t = to_compute_dtype(tensor.detach()).contiguous().cpu();
    const DtypeInfo* dtype = find_dtype(t.scalar_type());
    if (!dtype) throw UserError(path.string() + ": cannot store tensor \"" + name + "\" dtype");
    uint64_t bytes = static_cast<uint64_t>(t.numel()) * dtype->size;
    header[name] = {{"dtype", dtype->name},
                    {"shape", t.sizes().vec()},
                    {"data_offsets", {offset, offset + bytes}}};
    offset += bytes;
    data.push_back(t);
  }
  std::string h = header.dump();
  // Pad the header with spaces so the data starts 8-byte aligned (as the reference writer does).
  while ((8 + h.size()) % 8 != 0) h += ' ';
  std::string out;
  out.reserve(8 + h.size() + offset);
  uint64_t n = h.size();
  for (int i = 0; i < 8; ++i) out += static_cast<char>((n >> (8 * i)) & 0xff);
  out += h;
  for (const auto& t : data) {
    out.append(static_cast<const char*>(t.data_ptr()), t.numel() * t.element_size());
  }
  write_file_atomic(path, out);
}

TensorMap read_pytorch_bin(const fs::path& path) {
  // cohex's own weights-only reader (model/pytorch_bin.h), never LibTorch's general unpickler.
  TensorMap out;
  for (auto& [name, tensor] : parse_pytorch_bin(read_file(path), path.string())) {
    if (out.count(name)) throw UserError(path.string() + ": tensor \"" + name + "\" appears twice");
    out[name] = to_compute_dtype(tensor);
  }
  return out;
}

fs::path weights_file(const fs::path& dir) {
  // Transformers' order of preference: safetensors before pickles, one file before shards.
  for (const char* name : {"model.safetensors", "model.safetensors.index.json", "pytorch_model.bin",
                           "pytorch_model.bin.index.json"}) {
    if (fs::exists(dir / name)) return dir / name;
  }
  throw UserError(dir.string() +
                  ": no model.safetensors or pytorch_model.bin (nor a sharded index of either) "
                  "in the folder");
}

TensorMap read_sharded_weights(const fs::path& index_path) {
  const std::string index = index_path.string();
  const std::string text = read_file(index_path);
  const Json doc = parse_json(text, index);
  if (!doc.is_object() || !doc.contains("weight_map") || !doc["weight_map"].is_object()) {
    throw UserError(index + ": expected an object with a \"weight_map\" object (name -> shard)");
  }
  const bool safetensors =
      index.size() > 17 &&
      index.rfind(".safetensors.index.json") == index.size() - strlen(".safetensors.index.json");
  std::map<std::string, std::set<std::string>> by_shard;  // shard file -> the names listed for it
  for (const auto& [name, shard] : doc["weight_map"].items()) {
    if (!shard.is_string())
      throw UserError(index + ": weight_map \"" + name + "\" is not a string");
    const std::string file = shard.get<std::string>();
    // A shard is a file beside the index, never a path that leaves the folder.
    if (file.empty() || file.find('/') != std::string::npos || file == "." || file == "..") {
      throw UserError(index + ": weight_map \"" + name + "\": \"" + file +
                      "\" is not a file name beside the index");
    }
    by_shard[file].insert(name);
  }
  TensorMap out;
  for (const auto& [file, names] : by_shard) {
    const fs::path path = index_path.parent_path() / file;
    if (!fs::is_regular_file(path)) {
      throw UserError(index + ": shard " + file + " not found (beside the index)");
    }
    TensorMap shard = safetensors ? read_safetensors(path) : read_pytorch_bin(path);
    for (auto& [name, tensor] : shard) {
      // The weight map names one shard per tensor, so this also catches a tensor in two shards.
      if (!names.count(name)) {
        const auto& map = doc["weight_map"];
        throw UserError(
            path.string() + ": tensor \"" + name + "\" is not listed for this shard in " + index +
            (map.contains(name) ? " (the index puts it in " + map[name].get<std::string>() + ")"
                                : " (the index does not list it)"));
      }
      out[name] = std::move(tensor);
    }
    for (const std::string& name : names) {
      if (!out.count(name)) {
        throw UserError(index + ": tensor \"" + name + "\" is listed for " + file +
                        ", which does not hold it");
      }
    }
  }
  return out;
}

TensorMap read_model_weights(const fs::path& dir) {
  const fs::path file = weights_file(dir);
  const std::string name = file.filename().string();
  if (name == "model.safetensors") return read_safetensors(file);
  if (name == "pytorch_model.bin") return read_pytorch_bin(file);
  return read_sharded_weights(file);
}

LoadReport load_weights(torch::nn::Module& module,
                        const TensorMap& weights,
                        const std::string& source,
                        double init_std) {
  torch::NoGradGuard no_grad;
  LoadReport report;
  std::set<std::string> used;
  auto load_one = [&](const std::string& name, torch::Tensor& target, bool is_parameter) {
    auto it = weights.find(name);
    if (it == weights.end()) {
      if (!is_parameter) return;  // buffers are derived state; keep the module's own
      report.missing.push_back(name);
      // Hugging Face's _init_weights: Linear/Embedding weights ~ normal(0, initializer_range),
      // biases zero, LayerNorm weight one.
      const bool layer_norm = name.find("LayerNorm") != std::string::npos ||
                              name.find("layer_norm") != std::string::npos;
      if (name.size() >= 4 && name.compare(name.size() - 4, 4, "bias") == 0) {
        target.zero_();
      } else if (layer_norm && target.dim() == 1) {
        target.fill_(1.0);
      } else {
        target.normal_(0.0, init_std);
      }
      return;
    }
    used.insert(name);
    const torch::Tensor& src = it->second;
    if (src.sizes() != target.sizes()) {
      throw UserError(
          fmt::format("{}: tensor \"{}\" has shape {}, but the model (config.json) "
                      "expects {}",
                      source, name, shape_string(src.sizes()), shape_string(target.sizes())));
    }
    target.copy_(src);
  };
  for (auto& p : module.named_parameters(/*recurse=*/true)) load_one(p.key(), p.value(), true);
  for (auto& b : module.named_buffers(/*recurse=*/true)) load_one(b.key(), b.value(), false);
  for (const auto& [name, tensor] : weights) {
    if (!used.count(name)) report.unexpected.push_back(name);
  }
  return report;
}

void log_load_report(const LoadReport& report, const std::string& source) {
  if (!report.missing.empty()) {
    fmt::print(stderr,
               "cohex: warning: {}: {} weights not in the checkpoint, newly initialised: {}\n",
               source, report.missing.size(), fmt::join(report.missing, ", "));
  }
  // Transformers 4.27 saves the embeddings' position_ids buffer (an arange, derived state that
  // cohex computes) with every BERT/RoBERTa/DeBERTa checkpoint; leaving it unused is expected,
  // as in Transformers, and not worth a warning on every load.
  std::vector<std::string> unexpected;
  for (const auto& name : report.unexpected) {
    const std::string suffix = "embeddings.position_ids";
    const bool derived = name.size() >= suffix.size() &&
                         name.compare(name.size() - suffix.size(), suffix.size(), suffix) == 0;
    if (!derived) unexpected.push_back(name);
  }
  if (!unexpected.empty()) {
    fmt::print(stderr, "cohex: warning: {}: {} checkpoint tensors not used by the model: {}\n",
               source, unexpected.size(), fmt::join(unexpected, ", "));
  }
}

TensorMap state_dict(const torch::nn::Module& module) {
  TensorMap out;
  for (const auto& p : module.named_parameters(/*recurse=*/true)) out[p.key()] = p.value().detach();
  for (const auto& b : module.named_buffers(/*recurse=*/true)) out[b.key()] = b.value().detach();
  return out;
}

}  // namespace cohex::model
