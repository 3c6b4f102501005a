#include "model/weights_export.h"

#include <gtest/gtest.h>

#include "core/error.h"
#include "core/file_util.h"
#include "core/json_fields.h"
#include "model/weights.h"
#include "tests/testing.h"

namespace cohex::model {
namespace {
namespace fs = std::filesystem;

TEST(WeightsExport, ShardSizesAsTransformersReadsThem) {
  EXPECT_EQ(parse_shard_size("2GB"), 2000000000ull);
  EXPECT_EQ(parse_shard_size("500MB"), 500000000ull);
  EXPECT_EQ(parse_shard_size("10KB"), 10000ull);
  EXPECT_EQ(parse_shard_size("1GiB"), 1ull << 30);
  EXPECT_EQ(parse_shard_size("3mib"), 3ull << 20);
  EXPECT_EQ(parse_shard_size("8Gb"), 1000000000ull);  // bits
  EXPECT_EQ(parse_shard_size("4096"), 4096ull);
  for (const char* bad : {"", "GB", "2XB", "2.5GB", "-1", "0", "0MB"}) {
    EXPECT_NE(testing::user_error_of([&] { parse_shard_size(bad); }), "") << bad;
  }
  EXPECT_EQ(parse_weights_format("both"), WeightsFormat::kBoth);
  EXPECT_NE(testing::user_error_of([] { parse_weights_format("pt"); }).find("safetensors, bin"),
            std::string::npos);
}

NamedTensors four() {
  return {{"a", torch::ones({10})},  // 40 bytes
          {"b", torch::ones({10})},
          {"c", torch::ones({30})},  // 120 bytes: above the limit alone
          {"d", torch::arange(5)}};  // int64: 40 bytes
}

TEST(WeightsExport, ShardsSplitInOrderAndNeverEmpty) {
  const auto shards = shard_tensors(four(), 80);
  ASSERT_EQ(shards.size(), 3u);
  EXPECT_EQ(shards[0].size(), 2u);  // a, b: 80 bytes
  EXPECT_EQ(shards[1].size(), 1u);  // c alone
  EXPECT_EQ(shards[2][0].first, "d");
  EXPECT_EQ(shard_tensors(four(), 0).size(), 1u);
}

TEST(WeightsExport, ShardedFilesAndIndexReadBackBitIdentically) {
  const auto dir = testing::make_temp_dir("weights-export");
  const NamedTensors tensors = four();
  const auto files = write_weights(dir, tensors, WeightsFormat::kBoth, 80);
  EXPECT_EQ(files.size(), 8u);  // 3 shards + index, for each format
  for (const char* name : {"model-00001-of-00003.safetensors", "model-00003-of-00003.safetensors",
                           "model.safetensors.index.json", "pytorch_model-00002-of-00003.bin",
                           "pytorch_model.bin.index.json"}) {
    EXPECT_TRUE(fs::is_regular_file(dir / name)) << name;
  }
  const Json index = read_json_file((dir / "pytorch_model.bin.index.json").string());
  EXPECT_EQ(index.at("metadata").at("total_size"), 240);
  EXPECT_EQ(index.at("weight_map").at("c"), "pytorch_model-00002-of-00003.bin");
  EXPECT_EQ(weights_file(dir), dir / "model.safetensors.index.json");
  for (const char* name : {"model.safetensors.index.json", "pytorch_model.bin.index.json"}) {
    const TensorMap back = read_sharded_weights(dir / name);
    ASSERT_EQ(back.size(), 4u) << name;
    for (const auto& [key, t] : tensors) EXPECT_TRUE(torch::equal(back.at(key), t)) << key;
  }
}

TEST(WeightsExport, BrokenShardIndexesAreRefusedNamingTheFile) {
  const auto dir = testing::make_temp_dir("weights-export");
  write_weights(dir, four(), WeightsFormat::kBin, 80);
  const fs::path index = dir / "pytorch_model.bin.index.json";
  const Json good = read_json_file(index.string());
  auto error_with = [&](const std::function<void(Json*)>& change) {
    Json doc = good;
    change(&doc);
    write_file_atomic(index, doc.dump());
    return testing::user_error_of([&] { read_sharded_weights(index); });
  };
  std::string e = error_with([](Json* d) { (*d)["weight_map"]["d"] = "pytorch_model-09.bin"; });
  EXPECT_NE(e.find("shard pytorch_model-09.bin not found"), std::string::npos) << e;
  // "c" also listed in the first shard's file, which does not hold it.
  e = error_with([](Json* d) { (*d)["weight_map"]["c"] = "pytorch_model-00001-of-00003.bin"; });
  EXPECT_NE(e.find("\"c\""), std::string::npos) << e;
  // A tensor that the index does not list.
  e = error_with([](Json* d) { (*d)["weight_map"].erase("a"); });
  EXPECT_NE(e.find("tensor \"a\" is not listed"), std::string::npos) << e;
  e = error_with([](Json* d) { (*d)["weight_map"]["a"] = "../pytorch_model-00001-of-00003.bin"; });
  EXPECT_NE(e.find("not a file name beside the index"), std::string::npos) << e;
  e = error_with([](Json* d) { d->erase("weight_map"); });
  EXPECT_NE(e.find("weight_map"), std::string::npos) << e;
  // The same tensor in two shards: copy shard 1 over shard 2's name.
  write_file_atomic(index, good.dump());
  fs::copy_file(dir / "pytorch_model-00001-of-00003.bin", dir / "pytorch_model-00002-of-00003.bin",
                fs::copy_options::overwrite_existing);
  e = testing::user_error_of([&] { read_sharded_weights(index); });
  EXPECT_NE(e.find("pytorch_model-00002-of-00003.bin: tensor \"a\" is not listed for this shard"),
            std::string::npos)
      << e;
}

// The order PyTorch's state_dict() uses: each module's own parameters, then its own buffers,
// modules in pre-order (what Transformers' pytorch_model.bin files hold).
TEST(WeightsExport, OrderedStateDictIsPytorchsOrder) {
  struct Inner : torch::nn::Module {
    Inner() {
      register_buffer("ids", torch::arange(3));
      w = register_parameter("w", torch::ones({2}));
    }
    torch::Tensor w;
  };
  struct Outer : torch::nn::Module {
    Outer() {
      inner = register_module("inner", std::make_shared<Inner>());
      head = register_module("head", torch::nn::Linear(2, 2));
      scale = register_parameter("scale", torch::ones({1}));
    }
    std::shared_ptr<Inner> inner;
    torch::nn::Linear head{nullptr};
    torch::Tensor scale;
  };
  Outer m;
  std::vector<std::string> names;
  for (const auto& [name, t] : ordered_state_dict(m)) names.push_back(name);
  EXPECT_EQ(names, (std::vector<std::string>{"scale", "inner.w", "inner.ids", "head.weight",
                                             "head.bias"}));
}

}  // namespace
}  // namespace cohex::model
