// Int8 dynamic quantization (model/quantize.h) on the Hugging Face golden fixtures: the int8
// model's logits stay within kInt8Tolerance of the float32 model's on every case and on a padded
// batch of all cases, the predicted class agrees wherever float32's margin exceeds twice that,
// and the float32 model loaded beside it still gives the golden logits.

#include <gtest/gtest.h>

#include <algorithm>
#include <vector>

#include "model/auto.h"
#include "model/batching.h"
#include "model/quantize.h"
#include "tests/hf_golden.h"
#include "tests/testing.h"

namespace cohex::model {
namespace {

// The largest |int8 logit - float32 logit| allowed. The fixtures' logits lie in [-2.4, 1.3];
// measured int8 errors are at most 0.033 (bert-tiny, deberta-v3-tiny, roberta-tiny; one pair
// per forward or all 15 in one batch).
constexpr double kInt8Tolerance = 0.05;

// Every golden case padded into one batch, from their golden ids.
Batch all_cases_batch(const testing::GoldenModel& g) {
  std::vector<Encoding> encodings;
  for (const auto& c : g.golden.at("cases")) {
    Encoding e;
    e.input_ids = c.at("input_ids").get<std::vector<long long>>();
    if (c.contains("token_type_ids") && !c.at("token_type_ids").is_null()) {
      e.token_type_ids = c.at("token_type_ids").get<std::vector<long long>>();
    } else {
      e.token_type_ids.assign(e.input_ids.size(), 0);
    }
    encodings.push_back(std::move(e));
  }
  std::vector<const Encoding*> ptrs;
  for (const auto& e : encodings) ptrs.push_back(&e);
  return collate(ptrs, g.loaded.tokenizer->pad_id(), g.loaded.model->uses_token_type_ids());
}

// Rows of `fp32` [n, labels] whose top two logits differ by more than `margin`.
std::vector<int64_t> clear_rows(const torch::Tensor& fp32, double margin) {
  std::vector<int64_t> rows;
  for (int64_t r = 0; r < fp32.size(0); ++r) {
    const torch::Tensor top = std::get<0>(fp32[r].topk(2));
    if ((top[0] - top[1]).item<double>() > margin) rows.push_back(r);
  }
  return rows;
}

void expect_int8_close(const std::string& name) {
  testing::GoldenModel g(name);
  LoadOptions load;
  load.quiet = true;
  load.quantize = Quantize::kInt8;
  LoadedModel int8 = load_pretrained(g.dir, load);
  torch::NoGradGuard no_grad;

  double worst = 0;
  const auto& cases = g.golden.at("cases");
  for (size_t i = 0; i < cases.size(); ++i) {
    const Batch batch = g.case_batch(cases[i]);
    const torch::Tensor fp32 = g.loaded.model->forward(batch);
    const torch::Tensor q = int8.model->forward(batch);
    const double diff = testing::max_abs_diff(q, fp32);
    worst = std::max(worst, diff);
    EXPECT_LE(diff, kInt8Tolerance) << name << " case " << i;
    // The float32 model is untouched by the int8 one (process-wide engine included).
    EXPECT_LE(testing::max_abs_diff(fp32[0], testing::golden_float_tensor(cases[i].at("logits"))),
              g.golden.at("atol").get<double>())
        << name << " case " << i;
  }
  // The int8 layers really ran: float32's logits would match to the last bit.
  EXPECT_GT(worst, 1e-6) << name;

  const Batch batch = all_cases_batch(g);
  const torch::Tensor fp32 = g.loaded.model->forward(batch);
  const torch::Tensor q = int8.model->forward(batch);
  ASSERT_EQ(q.sizes(), fp32.sizes());
  EXPECT_LE(testing::max_abs_diff(q, fp32), kInt8Tolerance) << name << " padded batch";
  const std::vector<int64_t> rows = clear_rows(fp32, 2 * kInt8Tolerance);
  EXPECT_GE(rows.size(), 10u) << name << ": too few cases with a clear float32 decision";
  const torch::Tensor want = fp32.argmax(/*dim=*/1), got = q.argmax(/*dim=*/1);
  for (int64_t r : rows) {
    EXPECT_EQ(got[r].item<int64_t>(), want[r].item<int64_t>()) << name << " batch row " << r;
  }
}

TEST(Int8Golden, DebertaV3CloseToFloat32) { expect_int8_close("deberta-v3-tiny"); }
TEST(Int8Golden, BertCloseToFloat32) { expect_int8_close("bert-tiny"); }
TEST(Int8Golden, RobertaCloseToFloat32) { expect_int8_close("roberta-tiny"); }

}  // namespace
}  // namespace cohex::model
