// The Prometheus exposition of serve/metrics.h: cumulative buckets, +Inf, sum and count, and
// the counters by endpoint and status.

#include "serve/metrics.h"

#include <gtest/gtest.h>

namespace cohex::serve {
namespace {

bool has_line(const std::string& text, const std::string& line) {
  return text.find("\n" + line + "\n") != std::string::npos || text.rfind(line + "\n", 0) == 0;
}

TEST(ServeMetrics, HistogramBucketsAreCumulativeWithInfSumAndCount) {
  Histogram h({1, 2, 4});
  for (double v : {0.5, 1.0, 3.0, 9.0}) h.observe(v);
  const std::string text = h.exposition("x", "endpoint=\"/a\"");
  EXPECT_TRUE(has_line(text, "x_bucket{endpoint=\"/a\",le=\"1\"} 2")) << text;
  EXPECT_TRUE(has_line(text, "x_bucket{endpoint=\"/a\",le=\"2\"} 2")) << text;
  EXPECT_TRUE(has_line(text, "x_bucket{endpoint=\"/a\",le=\"4\"} 3")) << text;
  EXPECT_TRUE(has_line(text, "x_bucket{endpoint=\"/a\",le=\"+Inf\"} 4")) << text;
  EXPECT_TRUE(has_line(text, "x_sum{endpoint=\"/a\"} 13.5")) << text;
  EXPECT_TRUE(has_line(text, "x_count{endpoint=\"/a\"} 4")) << text;
  EXPECT_EQ(h.count(), 4);
}

TEST(ServeMetrics, ExpositionCountsRequestsBatchesAndReloads) {
  Metrics m;
  m.record_request("/v1/classify", 200, 0.003);
  m.record_request("/v1/classify", 200, 0.004);
  m.record_request("/v1/classify", 400, 0.001);
  m.record_batch(1);
  m.record_batch(5);
  m.record_reload(true);
  m.record_reload(false);
  m.set_queue_depth(7);
  const std::string text = m.exposition();
  EXPECT_TRUE(
      has_line(text, "cohex_http_requests_total{endpoint=\"/v1/classify\",status=\"200\"} 2"))
      << text;
  EXPECT_TRUE(
      has_line(text, "cohex_http_requests_total{endpoint=\"/v1/classify\",status=\"400\"} 1"))
      << text;
  EXPECT_TRUE(
      has_line(text, "cohex_http_request_duration_seconds_count{endpoint=\"/v1/classify\"} 3"))
      << text;
  EXPECT_TRUE(has_line(text, "cohex_batch_size_bucket{le=\"4\"} 1")) << text;
  EXPECT_TRUE(has_line(text, "cohex_batch_size_bucket{le=\"8\"} 2")) << text;
  EXPECT_TRUE(has_line(text, "cohex_batch_size_sum 6")) << text;
  EXPECT_TRUE(has_line(text, "cohex_queue_depth 7")) << text;
  EXPECT_TRUE(has_line(text, "cohex_model_reloads_total{result=\"ok\"} 1")) << text;
  EXPECT_TRUE(has_line(text, "cohex_model_reloads_total{result=\"failed\"} 1")) << text;
  EXPECT_TRUE(has_line(text, "# TYPE cohex_batch_size histogram")) << text;
  EXPECT_EQ(m.batches_over_one(), 1);
  EXPECT_GT(resident_memory_bytes(), 1 << 20);
}

}  // namespace
}  // namespace cohex::serve
