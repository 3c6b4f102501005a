// cohex bench --data/--infer-data: the padding policies process the tokens they
// promise, every policy runs the same number of steps, and bad options are UserErrors.

#include "train/bench_data.h"

#include <gtest/gtest.h>

#include "core/error.h"
#include "model/runtime.h"
#include "tests/testing.h"

namespace cohex::train {
namespace {

DataBenchOptions tiny_options() {
  DataBenchOptions o;
  o.train = (testing::source_dir() / "tests/testdata/pairs-small.tsv").string();
  o.infer = o.train;
  o.tokenizer = (testing::fixtures_dir() / "deberta-v3-tiny").string();
  o.infer_batch = 4;
  return o;
}

BenchOptions tiny_model() {
  BenchOptions b;
  b.arch = "tiny";
  b.batch = 4;
  return b;
}

TEST(DataBench, PoliciesPadAsDocumentedAndTakeTheSameSteps) {
  model::set_threads(1);
  const DataBenchResult r = run_data_bench(tiny_model(), tiny_options());
  ASSERT_EQ(r.epochs.size(), 3u);
  EXPECT_EQ(r.epochs[0].padding, "global");
  EXPECT_EQ(r.epochs[1].padding, "batch");
  EXPECT_EQ(r.epochs[2].padding, "bucket");
  const long long steps = (r.train.rows + 3) / 4;
  for (const auto& e : r.epochs) {
    EXPECT_EQ(e.steps, steps) << e.padding;
    EXPECT_GT(e.seconds, e.tokenize_s) << e.padding;
  }
  // global pads every row to the longest; per-batch policies pad less, but never below the real
  // tokens. (With 13 rows group_by_length's mega-batches are single batches, so bucketing is not
  // always below random batches here; its order is tested in data_test.)
  // train and infer are the same file here, so the dataset's longest is the file's.
  EXPECT_EQ(r.global_length, r.train.longest);
  EXPECT_EQ(r.epochs[0].padded_tokens, r.train.rows * r.train.longest);
  EXPECT_LE(r.epochs[1].padded_tokens, r.epochs[0].padded_tokens);
  EXPECT_LE(r.epochs[2].padded_tokens, r.epochs[0].padded_tokens);
  EXPECT_GE(static_cast<double>(r.epochs[1].padded_tokens), r.train.rows * r.train.mean_length);
  EXPECT_GE(static_cast<double>(r.epochs[2].padded_tokens), r.train.rows * r.train.mean_length);
  EXPECT_LT(r.train.mean_length, static_cast<double>(r.train.longest));

  ASSERT_EQ(r.infer.size(), 3u);
  EXPECT_EQ(r.infer[0].policy, "one-at-a-time-global");
  EXPECT_EQ(r.infer[0].forwards, r.test.rows);
  EXPECT_EQ(r.infer[0].padded_tokens, r.test.rows * r.test.longest);
  EXPECT_EQ(r.infer[1].forwards, r.test.rows);
  EXPECT_EQ(r.infer[2].forwards, (r.test.rows + 3) / 4);

  const OrderedJson j = r.to_json();
  EXPECT_EQ(j["train"]["epochs"].size(), 3u);
  EXPECT_EQ(j["infer"]["policies"].size(), 3u);
  EXPECT_TRUE(j.contains("peak_rss_mb"));
  EXPECT_NE(format_data_bench(r).find("faster"), std::string::npos);
}

TEST(DataBench, GlobalLengthCanBeGiven) {
  model::set_threads(1);
  DataBenchOptions o = tiny_options();
  o.infer.clear();
  o.paddings = {"global"};
  o.global_length = 120;
  const DataBenchResult r = run_data_bench(tiny_model(), o);
  ASSERT_EQ(r.epochs.size(), 1u);
  EXPECT_EQ(r.global_length, 120);
  EXPECT_GT(120, r.train.longest);
  EXPECT_EQ(r.epochs[0].padded_tokens, r.train.rows * 120);
  EXPECT_TRUE(r.infer.empty());
}

TEST(DataBench, BadOptionsAreUserErrors) {
  DataBenchOptions o = tiny_options();
  o.paddings = {"sideways"};
  EXPECT_THROW(run_data_bench(tiny_model(), o), UserError);
  o = tiny_options();
  o.tokenizer = "";
  EXPECT_THROW(run_data_bench(tiny_model(), o), UserError);
  o = tiny_options();
  o.train = "/nonexistent/train.tsv";
  EXPECT_THROW(run_data_bench(tiny_model(), o), UserError);
  o = DataBenchOptions{};
  EXPECT_THROW(run_data_bench(tiny_model(), o), UserError);  // neither --data nor --infer-data
}

}  // namespace
}  // namespace cohex::train
