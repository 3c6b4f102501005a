#include "serve/metrics.h"

#include <fmt/format.h>
#include <unistd.h>

#include <fstream>
#include <tuple>

namespace cohex::serve {

namespace {

const std::vector<double>& latency_bounds() {
  static const std::vector<double> kBounds = {0.001, 0.0025, 0.005, 0.01, 0.025, 0.05, 0.1,
                                              0.25,  0.5,    1,     2.5,  5,     10};
  return kBounds;
}

// A number as Prometheus reads it: integers without a fraction, others with enough digits.
std::string number(double v) { return fmt::format("{}", v); }

void header(std::string* out, const char* name, const char* type, const char* help) {
  *out += fmt::format("# HELP {} {}\n# TYPE {} {}\n", name, help, name, type);
}

}  // namespace

Histogram::Histogram(std::vector<double> bounds)
    : bounds_(std::move(bounds)), counts_(bounds_.size() + 1, 0) {}

void Histogram::observe(double value) {
  std::lock_guard<std::mutex> lock(mutex_);
  size_t k = 0;
  while (k < bounds_.size() && value > bounds_[k]) ++k;
  ++counts_[k];
  sum_ += value;
  ++total_;
}

long long Histogram::count() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return total_;
}

std::string Histogram::exposition(const std::string& name, const std::string& labels) const {
  std::lock_guard<std::mutex> lock(mutex_);
  const std::string sep = labels.empty() ? "" : labels + ",";
  std::string out;
  long long cumulative = 0;
  for (size_t k = 0; k < bounds_.size(); ++k) {
    cumulative += counts_[k];
    out += fmt::format("{}_bucket{{{}le=\"{}\"}} {}\n", name, sep, number(bounds_[k]), cumulative);
  }
  cumulative += counts_.back();
  out += fmt::format("{}_bucket{{{}le=\"+Inf\"}} {}\n", name, sep, cumulative);
  const std::string braces = labels.empty() ? "" : "{" + labels + "}";
  out +=
      fmt::format("{}_sum{} {}\n{}_count{} {}\n", name, braces, number(sum_), name, braces, total_);
  return out;
}

Metrics::Metrics() : batch_size_({1, 2, 4, 8, 16, 32, 64, 128, 256}) {}

void Metrics::record_request(const std::string& endpoint, int status, double seconds) {
  std::lock_guard<std::mutex> lock(mutex_);
  ++requests_[{endpoint, status}];
  auto it = latency_.find(endpoint);
  if (it == latency_.end()) {
    it = latency_
             .emplace(std::piecewise_construct, std::forward_as_tuple(endpoint),
                      std::forward_as_tuple(latency_bounds()))
             .first;
  }
  it->second.observe(seconds);
}

void Metrics::record_batch(int pairs) {
  batch_size_.observe(pairs);
  if (pairs > 1) ++batches_over_one_;
}

void Metrics::record_reload(bool ok) { ++(ok ? reloads_ok_ : reloads_failed_); }

long long Metrics::batches_over_one() const { return batches_over_one_; }

long long resident_memory_bytes() {
  std::ifstream statm("/proc/self/statm");
  long long size = 0;
  long long resident = 0;
  if (!(statm >> size >> resident)) return 0;
  return resident * static_cast<long long>(sysconf(_SC_PAGESIZE));
}

std::string Metrics::exposition() const {
  std::string out;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    header(&out, "cohex_http_requests_total", "counter",
           "HTTP requests answered, by endpoint and status code.");
    for (const auto& [key, count] : requests_) {
      out += fmt::format("cohex_http_requests_total{{endpoint=\"{}\",status=\"{}\"}} {}\n",
                         key.first, key.second, count);
    }
    header(&out, "cohex_http_request_duration_seconds", "histogram",
           "Time from a request's arrival to its answer, by endpoint.");
    for (const auto& [endpoint, histogram] : latency_) {
      out += histogram.exposition("cohex_http_request_duration_seconds",
                                  "endpoint=\"" + endpoint + "\"");
    }
  }
  header(&out, "cohex_batch_size", "histogram", "Pairs per forward pass of the model.");
  out += batch_size_.exposition("cohex_batch_size", "");
  header(&out, "cohex_queue_depth", "gauge", "Pairs waiting for the model.");
  out += fmt::format("cohex_queue_depth {}\n", queue_depth_.load());
  header(&out, "cohex_requests_in_flight", "gauge", "Requests accepted and not yet answered.");
  out += fmt::format("cohex_requests_in_flight {}\n", in_flight_.load());
  header(&out, "cohex_model_load_seconds", "gauge",
         "Seconds the serving model took to load and warm up.");
  out += fmt::format("cohex_model_load_seconds {}\n", number(model_load_seconds_.load()));
  header(&out, "cohex_model_reloads_total", "counter", "Model reloads, by result.");
  out += fmt::format("cohex_model_reloads_total{{result=\"ok\"}} {}\n", reloads_ok_.load());
  out += fmt::format("cohex_model_reloads_total{{result=\"failed\"}} {}\n", reloads_failed_.load());
  header(&out, "process_resident_memory_bytes", "gauge", "Resident memory size in bytes.");
  out += fmt::format("process_resident_memory_bytes {}\n", resident_memory_bytes());
  return out;
}

}  // namespace cohex::serve
