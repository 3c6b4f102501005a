// Export and weight loading against PyTorch itself (Debian's python3-torch,
// scripts/weights_fixtures.py): a cohex pytorch_model.bin loads with torch.load(weights_only=True)
// as the very state dict Transformers 4.27 saved for the fixture; checkpoints that torch.save wrote
// sharded, in float16 and in bfloat16 load in cohex with the golden logits (for the half-precision
// files, those of scripts/hf_reference.py on the same weights); an export cut into three shards
// reloads with identical logits.

#include <gtest/gtest.h>

#include "model/batching.h"
#include "model/weights.h"
#include "tests/command.h"
#include "train/export.h"
#include "train/model_init.h"
#include "train/test_fixtures.h"

namespace cohex::train {
namespace {
namespace fs = std::filesystem;
using testing::shell_quote;

// Debian's interpreter: python3-torch is installed for it (scripts/bootstrap.sh).
constexpr const char* kPython = "/usr/bin/python3";

testing::CommandResult run_script(const std::string& args) {
  return testing::run_command(
      std::string(kPython) + " " +
      shell_quote((testing::source_dir() / "scripts/weights_fixtures.py").string()) + " " + args);
}

fs::path fixture() { return testing::fixtures_dir() / "deberta-v3-tiny"; }

// Logits of every golden case, one at a time (unpadded, as the golden file has them).
std::vector<torch::Tensor> case_logits(const fs::path& dir) {
  InitializedModel m = load_model_folder(dir);
  m.model->eval();
  torch::NoGradGuard no_grad;
  std::vector<torch::Tensor> out;
  const Json golden = test::golden_deberta();  // held: a temporary's cases would dangle
  for (const auto& c : golden.at("cases")) {
    const model::Encoding e = m.tokenizer->encode_pair(c.at("premise").get<std::string>(),
                                                       c.at("hypothesis").get<std::string>(), 512);
    out.push_back(m.model->forward(
        model::collate({&e}, m.tokenizer->pad_id(), m.model->uses_token_type_ids()))[0]);
  }
  return out;
}

double worst_vs_golden(const fs::path& dir) {
  const auto logits = case_logits(dir);
  const Json golden = test::golden_deberta();
  const Json& cases = golden.at("cases");
  EXPECT_EQ(logits.size(), cases.size());
  EXPECT_GE(logits.size(), 5u);
  double worst = 0;
  for (size_t i = 0; i < logits.size(); ++i) {
    const auto want = cases.at(i).at("logits").get<std::vector<float>>();
    const torch::Tensor w = torch::tensor(want);
    worst = std::max(worst, (logits[i] - w).abs().max().item<double>());
  }
  return worst;
}

TEST(ExportGolden, PytorchBinIsTheStateDictTransformersSaved) {
  const fs::path out = testing::make_temp_dir("export-golden") / "export";
  export_model(fixture(), out, {model::WeightsFormat::kBin, 0, false});
  EXPECT_FALSE(fs::exists(out / "model.safetensors"));
  const auto r =
      run_script("check " + shell_quote(out.string()) + " " + shell_quote(fixture().string()));
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("ok   43 tensors"), std::string::npos) << r.output;
}

TEST(ExportGolden, TorchSavedShardedAndHalfPrecisionCheckpointsGiveTheGoldenLogits) {
  const fs::path dir = testing::make_temp_dir("export-golden");
  const auto r =
      run_script("make " + shell_quote(fixture().string()) + " " + shell_quote(dir.string()));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const double atol = test::golden_deberta().at("atol").get<double>();
  EXPECT_EQ(model::weights_file(dir / "sharded"), dir / "sharded" / "pytorch_model.bin.index.json");
  EXPECT_LE(worst_vs_golden(dir / "sharded"), atol);
  // The half-precision models' own golden logits (the fixture's cases through
  // scripts/hf_reference.py, Transformers 4.27 restated in PyTorch, on those weights upcast):
  // within 1e-3 of cohex's (the bound; the golden atol in practice).
  for (const char* name : {"fp16", "bf16"}) {
    const Json golden = read_json_file((dir / name / "golden.json").string());
    const auto logits = case_logits(dir / name);
    ASSERT_EQ(logits.size(), golden.at("logits").size()) << name;
    double worst = 0;
    for (size_t i = 0; i < logits.size(); ++i) {
      const torch::Tensor want = torch::tensor(golden.at("logits").at(i).get<std::vector<float>>());
      worst = std::max(worst, (logits[i] - want).abs().max().item<double>());
    }
    EXPECT_LE(worst, 1e-3) << name;
    EXPECT_LE(worst, atol) << name;
  }
  // And they differ from the float32 golden ones (the rounding moves float16 logits by about
  // 1e-3): the files were read in half precision, not replaced by float32 weights.
  EXPECT_GT(worst_vs_golden(dir / "fp16"), 1e-5);
  EXPECT_GT(worst_vs_golden(dir / "bf16"), 1e-5);
  // Reading is exact: the half-precision files give what the float32 weights rounded to that
  // precision give, bit for bit.
  for (const auto& [name, dtype] :
       {std::pair{"fp16", torch::kFloat16}, {"bf16", torch::kBFloat16}}) {
    model::TensorMap rounded = model::read_model_weights(fixture());
    for (auto& [key, t] : rounded) {
      if (t.is_floating_point()) t = t.to(dtype).to(torch::kFloat32);
    }
    const fs::path folder = testing::make_temp_dir("export-golden") / name;
    fs::copy(dir / name, folder, fs::copy_options::recursive);
    fs::remove(folder / "pytorch_model.bin");
    model::write_safetensors(folder / "model.safetensors", rounded);
    const auto want = case_logits(folder);
    const auto got = case_logits(dir / name);
    for (size_t i = 0; i < got.size(); ++i) EXPECT_TRUE(torch::equal(got[i], want[i])) << name;
  }
}

TEST(ExportGolden, AnExportInThreeShardsReloadsWithIdenticalLogits) {
  const fs::path out = testing::make_temp_dir("export-golden") / "sharded";
  // 60 kB of the fixture's 133,772 bytes: shards of 4, 28 and 11 tensors (the 52 kB word
  // embeddings start the second).
  export_model(fixture(), out, {model::WeightsFormat::kBoth, 60000, false});
  for (const char* name : {"model-00003-of-00003.safetensors", "model.safetensors.index.json",
                           "pytorch_model-00003-of-00003.bin", "pytorch_model.bin.index.json"}) {
    EXPECT_TRUE(fs::is_regular_file(out / name)) << name;
  }
  EXPECT_FALSE(fs::exists(out / "model-00004-of-00004.safetensors"));
  const auto want = case_logits(fixture());
  const auto got = case_logits(out);
  ASSERT_EQ(got.size(), want.size());
  for (size_t i = 0; i < got.size(); ++i) EXPECT_TRUE(torch::equal(got[i], want[i])) << i;
  // Without the safetensors files, the .bin shards are what loads.
  for (const auto& e : fs::directory_iterator(out)) {
    if (e.path().string().find("safetensors") != std::string::npos) fs::remove(e.path());
  }
  const auto from_bin = case_logits(out);
  for (size_t i = 0; i < got.size(); ++i) EXPECT_TRUE(torch::equal(from_bin[i], want[i])) << i;
}

}  // namespace
}  // namespace cohex::train
