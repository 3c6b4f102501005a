#include "model/pytorch_bin.h"

#include <gtest/gtest.h>

#include <cstring>
#include <map>
#include <set>

#include "core/error.h"
#include "core/file_util.h"
#include "model/weights.h"
#include "tests/testing.h"

namespace cohex::model {
namespace {

// The test reads the writer's zip with its own few lines on purpose, not with
// pytorch_bin_read.cpp's parser: a layout bug shared by the writer and the reader would pass a
// round trip, but not this independent reading of the central directory (and python3-torch's
// reading in train/export_golden_test.cpp).
uint64_t le(const std::string& b, size_t at, int n) {
  uint64_t v = 0;
  for (int i = 0; i < n; ++i)
    v |= static_cast<uint64_t>(static_cast<unsigned char>(b[at + i])) << (8 * i);
  return v;
}

// The entries of a stored (uncompressed) zip, read from its central directory: name -> (data
// offset, size).
std::map<std::string, std::pair<uint64_t, uint64_t>> zip_entries(const std::string& zip) {
  const size_t eocd = zip.rfind(std::string("PK\x05\x06", 4));
  EXPECT_NE(eocd, std::string::npos);
  const uint64_t count = le(zip, eocd + 10, 2);
  uint64_t at = le(zip, eocd + 16, 4);
  std::map<std::string, std::pair<uint64_t, uint64_t>> out;
  for (uint64_t i = 0; i < count; ++i) {
    EXPECT_EQ(le(zip, at, 4), 0x02014b50u);
    EXPECT_EQ(le(zip, at + 10, 2), 0u) << "stored, not compressed";
    const uint64_t size = le(zip, at + 24, 4);
    const uint64_t name_len = le(zip, at + 28, 2);
    const uint64_t local = le(zip, at + 42, 4);
    const std::string name = zip.substr(at + 46, name_len);
    const uint64_t data = local + 30 + le(zip, local + 26, 2) + le(zip, local + 28, 2);
    out[name] = {data, size};
    at += 46 + name_len + le(zip, at + 30, 2) + le(zip, at + 32, 2);
  }
  return out;
}

// What a walk of a pickle found: every opcode, every GLOBAL, and the dict keys in order.
struct PickleWalk {
  std::set<char> opcodes;
  std::set<std::string> globals;
  std::vector<std::string> strings;
};

// Walks protocol-2 opcodes by their argument layout (CPython's pickletools); fails the test on
// an opcode it does not know, so that nothing unexpected can hide in the stream.
PickleWalk walk_pickle(const std::string& p) {
  PickleWalk w;
  size_t i = 0;
  while (i < p.size()) {
    const char op = p[i++];
    w.opcodes.insert(op);
    switch (op) {
      case '\x80':
        i += 1;
        break;  // PROTO
      case 'K':
        i += 1;
        break;  // BININT1
      case 'M':
        i += 2;
        break;  // BININT2
      case 'J':
        i += 4;
        break;  // BININT
      case '\x8a':
        i += 1 + static_cast<unsigned char>(p[i]);
        break;     // LONG1
      case 'X': {  // BINUNICODE
        const uint64_t n = le(p, i, 4);
        w.strings.push_back(p.substr(i + 4, n));
        i += 4 + n;
        break;
      }
      case 'c': {  // GLOBAL "module\nname\n"
        const size_t a = p.find('\n', i);
        const size_t b = p.find('\n', a + 1);
        w.globals.insert(p.substr(i, a - i) + "." + p.substr(a + 1, b - a - 1));
        i = b + 1;
        break;
      }
      case '}':
      case '(':
      case 'u':
      case 't':
      case '\x85':
      case '\x86':
      case '\x87':
      case ')':
      case '\x89':
      case 'R':
      case 'Q':
        break;
      case '.':
        EXPECT_EQ(i, p.size()) << "bytes after STOP";
        return w;
      default:
        ADD_FAILURE() << "unknown opcode 0x" << std::hex << (static_cast<int>(op) & 0xff);
        return w;
    }
  }
  ADD_FAILURE() << "no STOP";
  return w;
}

NamedTensors sample() {
  torch::manual_seed(0);
  return {{"z.first", torch::randn({3, 5})},
          {"a.second", torch::arange(7, torch::kInt64).unsqueeze(0)},
          {"m.transposed", torch::randn({4, 6}).t()},  // not contiguous: written contiguous
          {"big", torch::randn({70000})},              // numel above BININT2
          {"rank5", torch::randn({1, 2, 1, 3, 2})},    // sizes above TUPLE3
          {"scalar", torch::tensor(1.5f)},             // 0-dim: empty size and stride
          {"half", torch::randn({4}).to(torch::kFloat16)}};
}

TEST(PytorchBin, ReadsBackBitIdentically) {
  const auto dir = testing::make_temp_dir("pytorch-bin");
  const NamedTensors tensors = sample();
  write_pytorch_bin(dir / "pytorch_model.bin", tensors);
  const TensorMap back = read_pytorch_bin(dir / "pytorch_model.bin");
  ASSERT_EQ(back.size(), tensors.size());
  for (const auto& [name, t] : tensors) {
    ASSERT_TRUE(back.count(name)) << name;
    const torch::Tensor want = t.is_floating_point() ? t.to(torch::kFloat32) : t;
    EXPECT_EQ(back.at(name).scalar_type(), want.scalar_type()) << name;
    EXPECT_TRUE(torch::equal(back.at(name), want)) << name;
  }
}

TEST(PytorchBin, PickleHoldsOnlyWhatWeightsOnlyLoadingAllows) {
  const std::string zip = pytorch_bin_bytes(sample(), "pytorch_model");
  const auto entries = zip_entries(zip);
  // torch.save's layout: one folder named after the file, data.pkl, one record per storage,
  // version; every record's data 64-byte aligned.
  std::set<std::string> names;
  for (const auto& [name, where] : entries) {
    names.insert(name);
    EXPECT_EQ(where.first % 64, 0u) << name;
  }
  std::set<std::string> want = {"pytorch_model/data.pkl", "pytorch_model/version"};
  for (int i = 0; i < 7; ++i) want.insert("pytorch_model/data/" + std::to_string(i));
  EXPECT_EQ(names, want);
  const auto& [v_at, v_size] = entries.at("pytorch_model/version");
  EXPECT_EQ(zip.substr(v_at, v_size), "3\n");
  const auto& [at, size] = entries.at("pytorch_model/data.pkl");
  const PickleWalk w = walk_pickle(zip.substr(at, size));
  EXPECT_EQ(w.globals,
            (std::set<std::string>{"collections.OrderedDict", "torch._utils._rebuild_tensor_v2",
                                   "torch.FloatStorage", "torch.LongStorage"}));
  // The opcodes torch/_weights_only_unpickler.py (torch 1.13) implements; no memo is used.
  const std::set<char> allowed = {'\x80', '}',    '(', 'u',    '.',    'X', 'c',
                                  'Q',    'J',    'K', 'M',    '\x8a', 't', '\x85',
                                  '\x86', '\x87', ')', '\x89', 'R'};
  for (char op : w.opcodes) EXPECT_TRUE(allowed.count(op)) << "opcode " << int(op & 0xff);
  // The keys come in the order given (state_dict order), each followed by its storage record.
  std::vector<std::string> keys;
  for (size_t i = 0; i < w.strings.size(); ++i) {
    if (i + 1 < w.strings.size() && w.strings[i + 1] == "storage") keys.push_back(w.strings[i]);
  }
  EXPECT_EQ(keys, (std::vector<std::string>{"z.first", "a.second", "m.transposed", "big", "rank5",
                                            "scalar", "half"}));
}

TEST(PytorchBin, RefusesADtypeItDoesNotWrite) {
  const auto dir = testing::make_temp_dir("pytorch-bin");
  const std::string e = testing::user_error_of([&] {
    write_pytorch_bin(dir / "x.bin", {{"mask", torch::ones({2}, torch::kBool)}});
  });
  EXPECT_NE(e.find("\"mask\""), std::string::npos) << e;
  EXPECT_FALSE(std::filesystem::exists(dir / "x.bin"));
}

// The reader runs no code and reads nothing out of bounds: each file below is one of ours with
// a few bytes changed in place (offsets stay valid), and each is refused naming what is wrong.
TEST(PytorchBin, TheReaderRefusesWhatIsNotAPlainStateDict) {
  const std::string good = pytorch_bin_bytes({{"w", torch::randn({3, 5})}}, "pytorch_model");
  ASSERT_EQ(parse_pytorch_bin(good, "good.bin").size(), 1u);
  auto patched = [&](const std::string& from, const std::string& to) {
    EXPECT_EQ(from.size(), to.size());
    std::string b = good;
    const size_t at = b.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    if (at != std::string::npos) b.replace(at, from.size(), to);
    return testing::user_error_of([&] { parse_pytorch_bin(b, "bad.bin"); });
  };
  std::string e = patched("torch\nFloatStorage\n", "posix\nsystem\n\n\n\n\n\n\n");
  EXPECT_NE(e.find("global posix.system is not allowed"), std::string::npos) << e;
  // numel 15 -> 16: the storage record holds 60 bytes.
  e = patched(std::string("cpuK\x0f", 5), std::string("cpuK\x10", 5));
  EXPECT_NE(e.find("holds 60 bytes, not 16 elements"), std::string::npos) << e;
  // size (3, 5) -> (4, 5) with strides (5, 1): the view would read past the storage.
  e = patched(std::string("K\x03K\x05\x86", 5), std::string("K\x04K\x05\x86", 5));
  EXPECT_NE(e.find("reaches element 19 of a storage of 15"), std::string::npos) << e;
  // An opcode a state dict never needs (here INST, which imports and calls).
  e = patched(std::string("\x80\x02}", 3), std::string("\x80\x02i", 3));
  EXPECT_NE(e.find("opcode 0x69"), std::string::npos) << e;
  for (size_t cut : {good.size() / 2, good.size() - 10, size_t{10}}) {
    e = testing::user_error_of([&] { parse_pytorch_bin(good.substr(0, cut), "short.bin"); });
    EXPECT_NE(e.find("short.bin: not a readable PyTorch zip checkpoint"), std::string::npos) << e;
  }
}

// What Python's pickler writes and LibTorch's unpickler could not read: a dict of one tensor
// (SETITEM, not SETITEMS), and the memo (BINPUT/BINGET) of every Transformers file.
TEST(PytorchBin, TheReaderTakesTorchSavesOwnOpcodes) {
  for (const char* name : {"deberta-v3-tiny", "bert-tiny", "roberta-tiny"}) {
    const auto dir = testing::fixtures_dir() / name;
    const NamedTensors bin = parse_pytorch_bin(read_file(dir / "pytorch_model.bin"), name);
    const TensorMap st = read_safetensors(dir / "model.safetensors");
    ASSERT_EQ(bin.size(), st.size()) << name;
    EXPECT_EQ(bin.front().first.find("embeddings.position_ids"), bin.front().first.size() - 23)
        << "the file's order is kept";
    for (const auto& [key, t] : bin) EXPECT_TRUE(torch::equal(t, st.at(key))) << key;
  }
  // Our MARK ... SETITEMS for one item, rewritten in place as Python writes it (SETITEM):
  // "}(" -> ")}" (an empty tuple under the dict stands in for the MARK) and "u." -> "s.".
  std::string one = pytorch_bin_bytes({{"w", torch::arange(4.0f)}}, "one");
  const size_t mark = one.find(std::string("\x80\x02}(", 4));
  const size_t stop = one.find(std::string("u.", 2), mark);
  ASSERT_NE(mark, std::string::npos);
  ASSERT_NE(stop, std::string::npos);
  one.replace(mark + 2, 2, ")}");
  one.replace(stop, 2, "s.");
  const NamedTensors back = parse_pytorch_bin(one, "one.bin");
  ASSERT_EQ(back.size(), 1u);
  EXPECT_TRUE(torch::equal(back[0].second, torch::arange(4.0f)));
}

}  // namespace
}  // namespace cohex::model
