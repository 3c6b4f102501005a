#pragma once
// `cohex serve`'s metrics in the Prometheus text exposition format (version 0.0.4): request
// counters by endpoint and status, latency and batch-size histograms, queue depth, model load
// time, reloads and the process's resident memory. Safe to update from any thread.

#include <array>
#include <atomic>
#include <map>
#include <mutex>
#include <string>
#include <utility>
#include <vector>

namespace cohex::serve {

/// A cumulative histogram with fixed upper bounds (Prometheus' `le` buckets, +Inf implied).
class Histogram {
 public:
  explicit Histogram(std::vector<double> bounds);
  void observe(double value);
  /// The `NAME_bucket`, `NAME_sum` and `NAME_count` lines, each with `labels` ("" or
  /// `endpoint="/v1/classify"`) before `le`.
  std::string exposition(const std::string& name, const std::string& labels) const;
  long long count() const;

 private:
  std::vector<double> bounds_;
  mutable std::mutex mutex_;
  std::vector<long long> counts_;  // per bound, not cumulative; the last is +Inf
  double sum_ = 0;
  long long total_ = 0;
};

/// Every metric of the server.
class Metrics {
 public:
  Metrics();

  /// One answered request: its endpoint (the route's path, or "other"), status and latency.
  void record_request(const std::string& endpoint, int status, double seconds);
  /// One forward pass over `pairs` pairs.
  void record_batch(int pairs);
  void set_queue_depth(long long pairs) { queue_depth_ = pairs; }
  void set_model_load_seconds(double seconds) { model_load_seconds_ = seconds; }
  void record_reload(bool ok);
  void set_in_flight(long long requests) { in_flight_ = requests; }

  /// Forward passes over more than one pair so far.
  long long batches_over_one() const;

  /// The whole exposition, process_resident_memory_bytes (from /proc/self/statm) included.
  std::string exposition() const;

 private:
  mutable std::mutex mutex_;
  std::map<std::pair<std::string, int>, long long> requests_;  // (endpoint, status) -> count
  std::map<std::string, Histogram> latency_;                   // endpoint -> seconds
  Histogram batch_size_;
  std::atomic<long long> batches_over_one_{0};
  std::atomic<long long> queue_depth_{0};
  std::atomic<double> model_load_seconds_{0};
  std::atomic<long long> reloads_ok_{0};
  std::atomic<long long> reloads_failed_{0};
  std::atomic<long long> in_flight_{0};
};

/// The process's resident set size in bytes (/proc/self/statm's second field × page size); 0
/// where it cannot be read.
long long resident_memory_bytes();

}  // namespace cohex::serve
