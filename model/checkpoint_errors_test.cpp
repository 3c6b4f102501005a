// Corrupt or mismatched checkpoints: each is a UserError naming the file (and the tensor where
// there is one), never a crash, and `cohex predict` exits with status 2. The broken folders are
// built in a temp dir from the bert-tiny fixture.

#include <gtest/gtest.h>
#include <zlib.h>

#include <fstream>

#include "core/error.h"
#include "core/file_util.h"
#include "core/json_fields.h"
#include "model/auto.h"
#include "model/pytorch_bin.h"
#include "tests/testing.h"

namespace cohex::model {
namespace {

namespace fs = std::filesystem;

// A zip of stored entries, as torch.save writes one (local headers, central directory, end
// record; CRC-32 filled in so that Python's zipfile and torch.load would open it).
std::string stored_zip(const std::vector<std::pair<std::string, std::string>>& entries) {
  auto le = [](uint64_t v, int n) {
    std::string b;
    for (int i = 0; i < n; ++i) b += static_cast<char>((v >> (8 * i)) & 0xff);
    return b;
  };
  auto crc32 = [](const std::string& data) {
    return static_cast<uint32_t>(
        crc32_z(0L, reinterpret_cast<const Bytef*>(data.data()), data.size()));
  };
  std::string out, central;
  for (const auto& [name, data] : entries) {
    const std::string common = le(20, 2) + le(0, 2) + le(0, 2) + le(0, 4) + le(crc32(data), 4) +
                               le(data.size(), 4) + le(data.size(), 4) + le(name.size(), 2) +
                               le(0, 2);
    central += le(0x02014b50, 4) + le(20, 2) + common + le(0, 2) + le(0, 2) + le(0, 2) + le(0, 4) +
               le(out.size(), 4) + name;
    out += le(0x04034b50, 4) + common + name + data;
  }
  return out + central + le(0x06054b50, 4) + le(0, 2) + le(0, 2) + le(entries.size(), 2) +
         le(entries.size(), 2) + le(central.size(), 4) + le(out.size(), 4) + le(0, 2);
}

// A copy of the bert-tiny folder whose files a test may break, plus an input file.
class CheckpointErrors : public ::testing::Test {
 protected:
  void SetUp() override {
    src_ = testing::fixtures_dir() / "bert-tiny";
    dir_ = testing::make_temp_dir("ckpt") / "model";
    fs::create_directories(dir_);
    for (const auto& entry : fs::directory_iterator(src_)) {
      fs::copy_file(entry.path(), dir_ / entry.path().filename());
      fs::permissions(dir_ / entry.path().filename(),
                      fs::perms::owner_read | fs::perms::owner_write);
    }
    input_ = dir_.parent_path() / "pairs.jsonl";
    write_file_atomic(input_, "{\"premise\": \"Robot sees a mug.\", \"hypothesis\": \"mug\"}\n");
  }

  // The safetensors file split into its header (JSON) and data bytes.
  void read_safetensors_parts(OrderedJson* header, std::string* data) const {
    std::string bytes = read_file(dir_ / "model.safetensors");
    uint64_t n = 0;
    for (int i = 7; i >= 0; --i) n = (n << 8) | static_cast<unsigned char>(bytes[i]);
    *header = OrderedJson::parse(bytes.substr(8, n));
    *data = bytes.substr(8 + n);
  }

  void write_safetensors_parts(const OrderedJson& header, const std::string& data) const {
    std::string h = header.dump();
    std::string out;
    uint64_t n = h.size();
    for (int i = 0; i < 8; ++i) out += static_cast<char>((n >> (8 * i)) & 0xff);
    write_file_atomic(dir_ / "model.safetensors", out + h + data);
  }

  // load_pretrained fails with a UserError whose message holds every string in `parts`, and
  // `cohex predict` on the folder exits with status 2.
  void expect_user_error(const std::vector<std::string>& parts) const {
    LoadOptions quiet;
    quiet.quiet = true;
    try {
      load_pretrained(dir_, quiet);
      ADD_FAILURE() << "load_pretrained accepted the broken folder";
    } catch (const UserError& e) {
      std::string msg = e.what();
      EXPECT_EQ(msg.find('\n'), std::string::npos) << "one line expected: " << msg;
      for (const auto& p : parts) EXPECT_NE(msg.find(p), std::string::npos) << p << " in: " << msg;
    }
    auto result = testing::run_cohex("-q predict --model " + testing::shell_quote(dir_.string()) +
                                     " --input " + testing::shell_quote(input_.string()));
    EXPECT_EQ(result.exit_code, kExitUserError) << result.output;
    EXPECT_NE(result.output.find("error:"), std::string::npos) << result.output;
  }

  fs::path src_, dir_, input_;
};

TEST_F(CheckpointErrors, IntactCopyLoads) {
  // The baseline the other tests break: the copied folder itself is fine.
  LoadOptions quiet;
  quiet.quiet = true;
  EXPECT_NO_THROW(load_pretrained(dir_, quiet));
  auto result = testing::run_cohex("-q predict --model " + testing::shell_quote(dir_.string()) +
                                   " --input " + testing::shell_quote(input_.string()));
  EXPECT_EQ(result.exit_code, 0) << result.output;
}

TEST_F(CheckpointErrors, TruncatedSafetensors) {
  std::string bytes = read_file(dir_ / "model.safetensors");
  write_file_atomic(dir_ / "model.safetensors", bytes.substr(0, bytes.size() * 2 / 3));
  // The tensors whose data lay past the cut are out of range.
  expect_user_error({"model.safetensors", "tensor \""});
}

TEST_F(CheckpointErrors, HeaderLengthPastTheEnd) {
  std::string bytes = read_file(dir_ / "model.safetensors");
  uint64_t huge = bytes.size() * 4;
  for (int i = 0; i < 8; ++i) bytes[i] = static_cast<char>((huge >> (8 * i)) & 0xff);
  write_file_atomic(dir_ / "model.safetensors", bytes);
  expect_user_error({"model.safetensors", "header length"});
}

TEST_F(CheckpointErrors, OffsetsOutOfRange) {
  OrderedJson header;
  std::string data;
  read_safetensors_parts(&header, &data);
  const std::string name = "bert.pooler.dense.bias";
  ASSERT_TRUE(header.contains(name));
  uint64_t begin = header[name]["data_offsets"][0].get<uint64_t>();
  uint64_t len = header[name]["data_offsets"][1].get<uint64_t>() - begin;
  header[name]["data_offsets"] = {data.size() + 16, data.size() + 16 + len};
  write_safetensors_parts(header, data);
  expect_user_error({"model.safetensors", name});
}

TEST_F(CheckpointErrors, WrongDtypeSize) {
  OrderedJson header;
  std::string data;
  read_safetensors_parts(&header, &data);
  const std::string name = "classifier.weight";
  ASSERT_EQ(header[name]["dtype"], "F32");
  header[name]["dtype"] = "F16";  // half the bytes the offsets hold
  write_safetensors_parts(header, data);
  expect_user_error({"model.safetensors", name});
}

TEST_F(CheckpointErrors, ShapeDisagreesWithConfig) {
  Json config = read_json_file((dir_ / "config.json").string());
  config["vocab_size"] = config["vocab_size"].get<int>() + 3;
  write_file_atomic(dir_ / "config.json", config.dump(2));
  expect_user_error({"model.safetensors", "bert.embeddings.word_embeddings.weight"});
}

TEST_F(CheckpointErrors, MissingConfigJson) {
  fs::remove(dir_ / "config.json");
  expect_user_error({(dir_ / "config.json").string()});
}

TEST_F(CheckpointErrors, CorruptPytorchBin) {
  fs::remove(dir_ / "model.safetensors");
  std::string bytes = read_file(dir_ / "pytorch_model.bin");
  write_file_atomic(dir_ / "pytorch_model.bin", bytes.substr(0, bytes.size() / 2));
  expect_user_error({"pytorch_model.bin"});
}

TEST_F(CheckpointErrors, NoWeightsAtAll) {
  fs::remove(dir_ / "model.safetensors");
  fs::remove(dir_ / "pytorch_model.bin");
  expect_user_error({dir_.string(), "pytorch_model.bin"});
}

TEST_F(CheckpointErrors, UnsupportedConfigFieldIsNamed) {
  Json config = read_json_file((dir_ / "config.json").string());
  config["position_embedding_type"] = "relative_key";
  write_file_atomic(dir_ / "config.json", config.dump(2));
  expect_user_error({"config.json", "position_embedding_type"});
}

// What pickle.loads would run (GLOBAL os system, MARK, the command, TUPLE, REDUCE): the classic
// malicious checkpoint. cohex's weights-only reader refuses it at the GLOBAL, `cohex predict`
// exits with status 2, and the command never runs.
TEST_F(CheckpointErrors, PickleThatRunsCodeIsRefusedAndRunsNothing) {
  fs::remove(dir_ / "model.safetensors");
  const fs::path marker = dir_.parent_path() / "executed";
  const std::string command = "touch " + marker.string();
  std::string length;
  for (int i = 0; i < 4; ++i) length += static_cast<char>((command.size() >> (8 * i)) & 0xff);
  const std::string pickle =
      std::string("\x80\x02", 2) + "cos\nsystem\n(X" + length + command + "tR.";
  write_file_atomic(dir_ / "pytorch_model.bin", stored_zip({{"pytorch_model/data.pkl", pickle},
                                                            {"pytorch_model/version", "3\n"}}));
  expect_user_error({(dir_ / "pytorch_model.bin").string(), "global os.system is not allowed"});
  EXPECT_FALSE(fs::exists(marker)) << "the pickle's command ran";
}

// A pickle may nest containers deeper than a recursive release has stack for (a list in a list,
// half a million times: 1 MB), or put a list inside itself through the memo, which reference
// counting never frees (AddressSanitizer's leak check sees it: fuzz/regressions/pytorch_bin/).
// Both are refused as not a state dict, and taken apart without recursion.
TEST(PytorchBinDepth, DeeplyNestedAndSelfHoldingContainersAreRefused) {
  const size_t depth = 500000;
  const std::string nested =
      std::string("\x80\x02", 2) + std::string(depth, ']') + std::string(depth - 1, 'a') + ".";
  const std::string cycle =
      std::string("\x80\x02", 2) + "]q" + std::string(1, '\0') + "h" + std::string(1, '\0') + "a.";
  for (const std::string& pickle : {nested, cycle}) {
    const std::string e = testing::user_error_of([&] {
      parse_pytorch_bin(stored_zip({{"archive/data.pkl", pickle}}), "deep.bin");
    });
    EXPECT_NE(e.find("deep.bin: expected a state dict"), std::string::npos) << e;
  }
}

}  // namespace
}  // namespace cohex::model
