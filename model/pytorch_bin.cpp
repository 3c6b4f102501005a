#include "model/pytorch_bin.h"

#include <zlib.h>

#include <cstdint>
#include <limits>

#include "core/error.h"
#include "core/file_util.h"

namespace cohex::model {
namespace {

// Pickle opcodes (CPython Lib/pickle.py), the subset torch's weights-only unpickler reads.
constexpr char kProto = '\x80', kEmptyDict = '}', kMark = '(', kSetItems = 'u', kStop = '.',
               kBinUnicode = 'X', kGlobal = 'c', kBinPersId = 'Q', kBinInt = 'J', kBinInt1 = 'K',
               kBinInt2 = 'M', kLong1 = '\x8a', kTuple = 't', kTuple1 = '\x85', kTuple2 = '\x86',
               kTuple3 = '\x87', kEmptyTuple = ')', kNewFalse = '\x89', kReduce = 'R';

void put_le(std::string* out, uint64_t v, int bytes) {
  for (int i = 0; i < bytes; ++i) out->push_back(static_cast<char>((v >> (8 * i)) & 0xff));
}

class PickleWriter {
 public:
  void proto() { out_ += {kProto, '\x02'}; }
  void op(char c) { out_ += c; }
  void global(const std::string& module, const std::string& name) {
    out_ += kGlobal + module + '\n' + name + '\n';
  }
  void str(const std::string& s) {
    out_ += kBinUnicode;
    put_le(&out_, s.size(), 4);
    out_ += s;
  }
  // The shortest encoding, as CPython's pickler chooses it.
  void integer(int64_t v) {
    if (v >= 0 && v < 256) {
      out_ += kBinInt1;
      put_le(&out_, static_cast<uint64_t>(v), 1);
    } else if (v >= 0 && v < 65536) {
      out_ += kBinInt2;
      put_le(&out_, static_cast<uint64_t>(v), 2);
    } else if (v >= std::numeric_limits<int32_t>::min() &&
               v <= std::numeric_limits<int32_t>::max()) {
      out_ += kBinInt;
      put_le(&out_, static_cast<uint32_t>(static_cast<int32_t>(v)), 4);
    } else {
      // LONG1: little-endian two's complement, 8 bytes is always enough for int64.
      out_ += {kLong1, '\x08'};
      put_le(&out_, static_cast<uint64_t>(v), 8);
    }
  }
  void int_tuple(at::IntArrayRef values) {
    if (values.empty()) {
      out_ += kEmptyTuple;
      return;
    }
    if (values.size() > 3) out_ += kMark;
    for (int64_t v : values) integer(v);
    const char sized[] = {kTuple1, kTuple2, kTuple3};
    out_ += values.size() <= 3 ? sized[values.size() - 1] : kTuple;
  }
  const std::string& bytes() const { return out_; }

 private:
  std::string out_;
};

// CRC-32 (ISO 3309, the zip checksum), zlib's.
uint32_t crc32(const std::string& data) {
  return static_cast<uint32_t>(
      crc32_z(0L, reinterpret_cast<const Bytef*>(data.data()), data.size()));
}

// An uncompressed zip as PyTorch's stream writer makes it: each entry's data aligned to 64
// bytes by an extra field of padding (torch reads storages in place from aligned offsets).
class ZipWriter {
 public:
  explicit ZipWriter(std::string* out) : out_(out) {}

  void add(const std::string& name, const std::string& data) {
    constexpr size_t kAlignment = 64;
    const uint64_t offset = out_->size();
    const size_t header = 30 + name.size();
    // The padding extra field has a 4-byte header of its own.
    size_t pad = (kAlignment - (offset + header + 4) % kAlignment) % kAlignment;
    const uint32_t crc = crc32(data);
    check_size(offset + header + 4 + pad + data.size());
    put_le(out_, 0x04034b50, 4);  // local file header
    put_le(out_, 0, 2);           // version needed (as torch writes)
    put_le(out_, 0x0800, 2);      // flags: UTF-8 names
    put_le(out_, 0, 2);           // stored
    put_le(out_, 0, 4);           // time and date (zero, as torch writes)
    put_le(out_, crc, 4);
    put_le(out_, data.size(), 4);
    put_le(out_, data.size(), 4);
    put_le(out_, name.size(), 2);
    put_le(out_, 4 + pad, 2);
    *out_ += name;
    put_le(out_, 0x4246, 2);  // "FB", the padding field's id in torch's writer
    put_le(out_, pad, 2);
    out_->append(pad, 'Z');
    *out_ += data;
    entries_.push_back({name, crc, data.size(), offset});
  }

  void finish() {
    const uint64_t start = out_->size();
    for (const Entry& e : entries_) {
      put_le(out_, 0x02014b50, 4);  // central directory header
      put_le(out_, 0, 2);           // version made by
      put_le(out_, 0, 2);           // version needed
      put_le(out_, 0x0800, 2);
      put_le(out_, 0, 2);
      put_le(out_, 0, 4);
      put_le(out_, e.crc, 4);
      put_le(out_, e.size, 4);
      put_le(out_, e.size, 4);
      put_le(out_, e.name.size(), 2);
      put_le(out_, 0, 2);  // extra
      put_le(out_, 0, 2);  // comment
      put_le(out_, 0, 2);  // disk
      put_le(out_, 0, 2);  // internal attributes
      put_le(out_, 0, 4);  // external attributes
      put_le(out_, e.offset, 4);
      *out_ += e.name;
    }
    const uint64_t size = out_->size() - start;
    check_size(out_->size() + 22);
    if (entries_.size() > 0xFFFF) throw UserError("pytorch_model.bin: too many tensors for zip");
    put_le(out_, 0x06054b50, 4);  // end of central directory
    put_le(out_, 0, 4);
    put_le(out_, entries_.size(), 2);
    put_le(out_, entries_.size(), 2);
    put_le(out_, size, 4);
    put_le(out_, start, 4);
    put_le(out_, 0, 2);
  }

 private:
  struct Entry {
    std::string name;
    uint32_t crc;
    uint64_t size;
    uint64_t offset;
  };
  static void check_size(uint64_t bytes) {
    if (bytes > 0xFFFFFFFFull) {
      throw UserError(
          "pytorch_model.bin: above 4 GiB, which needs zip64 (not written): export with "
          "--max-shard-size");
    }
  }
  std::string* out_;
  std::vector<Entry> entries_;
};

}  // namespace

std::string pytorch_bin_bytes(const NamedTensors& tensors, const std::string& stem) {
  PickleWriter p;
  std::vector<std::string> storages;
  p.proto();
  p.op(kEmptyDict);
  p.op(kMark);
  for (const auto& [name, given] : tensors) {
    torch::Tensor t = given.detach().cpu();
    const char* storage = nullptr;
    if (t.is_floating_point()) {
      t = t.to(torch::kFloat32);
      storage = "FloatStorage";
    } else if (t.scalar_type() == torch::kInt64 || t.scalar_type() == torch::kInt32) {
      t = t.to(torch::kInt64);
      storage = "LongStorage";
    } else {
      throw UserError("pytorch_model.bin: tensor \"" + name +
                      "\" has a dtype cohex does not write");
    }
    t = t.contiguous();
    const std::string key = std::to_string(storages.size());
    storages.emplace_back(static_cast<const char*>(t.data_ptr()), t.numel() * t.element_size());
    p.str(name);
    p.global("torch._utils", "_rebuild_tensor_v2");
    p.op(kMark);
    p.op(kMark);
    p.str("storage");
    p.global("torch", storage);
    p.str(key);
    p.str("cpu");
    p.integer(t.numel());
    p.op(kTuple);
    p.op(kBinPersId);
    p.integer(0);  // storage offset
    p.int_tuple(t.sizes());
    p.int_tuple(t.strides());
    p.op(kNewFalse);  // requires_grad
    p.global("collections", "OrderedDict");
    p.op(kEmptyTuple);
    p.op(kReduce);  // backward hooks: an empty OrderedDict
    p.op(kTuple);
    p.op(kReduce);
  }
  p.op(kSetItems);
  p.op(kStop);

  std::string out;
  ZipWriter zip(&out);
  zip.add(stem + "/data.pkl", p.bytes());
  for (size_t i = 0; i < storages.size(); ++i) {
    zip.add(stem + "/data/" + std::to_string(i), storages[i]);
  }
  zip.add(stem + "/version", "3\n");
  zip.finish();
  return out;
}

void write_pytorch_bin(const std::filesystem::path& path, const NamedTensors& tensors) {
  write_file_atomic(path, pytorch_bin_bytes(tensors, path.stem().string()));
}

}  // namespace cohex::model
