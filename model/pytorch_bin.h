#pragma once
// Writing `pytorch_model.bin` as PyTorch's zip serialisation: what `torch.save`
// writes for a state dict, so that Transformers 4.2x without the safetensors package and
// `torch.load(..., weights_only=True)` (torch >= 1.13) both load a cohex export.
//
// The file is an uncompressed zip whose entries sit under one folder named after the file
// (`pytorch_model/` for pytorch_model.bin, as torch.save names it):
//   <stem>/data.pkl   a protocol-2 pickle of a dict name -> tensor, each tensor written as
//                     torch._utils._rebuild_tensor_v2(persistent storage, offset, size, stride,
//                     False, collections.OrderedDict()) with the storage a persistent id
//                     ('storage', torch.<Type>Storage, '<key>', 'cpu', numel), the layout of
//                     Transformers 4.27's files (../shared/fixtures/hf-tiny/*/pytorch_model.bin)
//   <stem>/data/<key> each storage's little-endian bytes, aligned to 64 bytes in the file
//   <stem>/version    "3\n"
// Only the opcodes and globals that torch's weights-only unpickler accepts are written: no code
// objects, no memo. (LibTorch's own torch::pickle_save tags the dict with
// torch.jit._pickle.restore_type_tag, which weights_only=True refuses.)

#include <torch/types.h>

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

namespace cohex::model {

/// Tensors by name, in file (state-dict) order.
using NamedTensors = std::vector<std::pair<std::string, torch::Tensor>>;

/// Reading (a checkpoint never executes anything, unlike an unrestricted unpickler): the zip is
/// parsed with every offset and size bounds-checked (zip64 included, stored entries only, as
/// torch.save writes them), and data.pkl is run by a small pickle machine that knows only what a
/// state dict needs, like torch.load(weights_only=True): the opcodes of protocols 2-4 for dicts,
/// lists, tuples, strings, ints, floats, booleans and None, the memo, and the globals
/// collections.OrderedDict, torch._utils._rebuild_tensor_v2 / _rebuild_parameter and the
/// torch.*Storage classes; anything else is a UserError naming the file, the byte and the
/// opcode or global. (LibTorch's own unpickler rejects SETITEM, which Python's pickler writes for
/// a dict of one tensor: a shard holding one large embedding.)
///
/// Returns the state dict's tensors in the file's order, each a contiguous copy in the stored
/// dtype.
NamedTensors parse_pytorch_bin(const std::string& bytes, const std::string& source);

/// The bytes of a pytorch_model.bin holding `tensors` in their order: float tensors as float32,
/// integer tensors as int64, each contiguous. `stem` names the zip's folder. Throws UserError
/// for a dtype it cannot store or for a file above 4 GiB (zip64 is not written; shard it).
std::string pytorch_bin_bytes(const NamedTensors& tensors, const std::string& stem);

/// Writes pytorch_bin_bytes(tensors, path's stem) to `path` atomically.
void write_pytorch_bin(const std::filesystem::path& path, const NamedTensors& tensors);

}  // namespace cohex::model
