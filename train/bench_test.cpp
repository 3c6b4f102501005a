// cohex bench: the FLOP count against hand-computed values, and a tiny run that
// reports every field the issue asks for.

#include "train/bench.h"

#include <gtest/gtest.h>

#include "core/error.h"
#include "model/runtime.h"

namespace cohex::train {
namespace {

TEST(Bench, DebertaV3BaseFlopsMatchTheHandCount) {
  // T = 8·128 tokens, H = 768, I = 3072, S = 128, 2k = 512 relative positions, 12 layers:
  //   projections 8·T·H² = 4.832e9, feed-forward 4·T·H·I = 9.664e9, attention 4·T·S·H =
  //   0.403e9, relative projections 2 terms · 2·2k·H² = 1.208e9, c2p + p2c 2 · 2·T·2k·H =
  //   1.611e9 → 17.718e9 per layer, 212.6e9 in all (≈ 0.21 TFLOP forward).
  const double t = 8 * 128, h = 768, i = 3072, s = 128, p = 512;
  const double expected =
      12 * (8 * t * h * h + 4 * t * h * i + 4 * t * s * h + 2 * 2 * p * h * h + 2 * 2 * t * p * h);
  const double got = count_forward_flops(bench_preset_config("deberta-v3-base"), 8, 128);
  EXPECT_DOUBLE_EQ(got, expected);
  EXPECT_NEAR(got / 1e12, 0.2126, 1e-3);
}

TEST(Bench, BertHasNoRelativeTerms) {
  const double t = 4 * 64, h = 768, i = 3072, s = 64;
  EXPECT_DOUBLE_EQ(count_forward_flops(bench_preset_config("bert-base"), 4, 64),
                   12 * (8 * t * h * h + 4 * t * h * i + 4 * t * s * h));
}

TEST(Bench, UnknownPresetAndBadOptionsAreUserErrors) {
  EXPECT_THROW(bench_preset_config("gpt-5"), UserError);
  BenchOptions o;
  o.arch = "tiny";
  o.mode = "sideways";
  EXPECT_THROW(run_bench(o), UserError);
  o.mode = "both";
  o.seq = 4096;  // beyond the 512 positions
  EXPECT_THROW(run_bench(o), UserError);
}

TEST(Bench, TinyRunReportsEveryField) {
  model::set_threads(1);
  BenchOptions o;
  o.arch = "tiny";
  o.batch = 2;
  o.seq = 16;
  o.steps = 1;
  BenchResult r = run_bench(o);
  EXPECT_GT(r.train_step_s, 0.0);
  EXPECT_GT(r.infer_batch_s, 0.0);
  EXPECT_GT(r.gflops, 0.0);
  EXPECT_GT(r.gemm_gflops, 0.0);
  EXPECT_GT(r.peak_rss_mb, 0.0);
  EXPECT_DOUBLE_EQ(r.tokens_per_s, 2 * 16 / r.train_step_s);
  const OrderedJson j = r.to_json();
  for (const char* key : {"arch", "batch", "seq", "train_step_s", "infer_batch_s", "tokens_per_s",
                          "gflops", "gemm_gflops", "peak_rss_mb"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  EXPECT_EQ(j["arch"], "tiny");
  EXPECT_EQ(j["batch"], 2);
  // Inference only: the training step was not timed, so its fields are null, not 0.
  o.mode = "infer";
  const OrderedJson infer = run_bench(o).to_json();
  EXPECT_TRUE(infer["train_step_s"].is_null());
  EXPECT_TRUE(infer["gflops"].is_null());
  EXPECT_GT(infer["infer_batch_s"].get<double>(), 0.0);
}

}  // namespace
}  // namespace cohex::train
