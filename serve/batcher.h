#pragma once
// Dynamic batching: one worker thread owns the forward passes; requests from any thread put
// their pairs into one bounded queue and wait for their results. The worker takes the oldest
// waiting pair and every other waiting pair of the same model snapshot and the same length
// bucket (token lengths rounded up to a multiple of bucket_tokens; up to max_batch), waiting up
// to max_wait for more to arrive, and runs them as one batch through model::predict, the path
// `cohex predict` takes (padded to the batch's longest). A pair's probabilities then equal
// `cohex predict --batch-size 1`'s within float rounding, not bit for bit: OpenBLAS's sgemm
// computes a row with a different micro-kernel depending on where it falls in the batch
// (docs/serve.md, Batching); with max_batch 1 they are bit-identical.

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <deque>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "model/predict.h"
#include "serve/metrics.h"
#include "serve/model_slot.h"

namespace cohex::serve {

using Clock = std::chrono::steady_clock;

/// When the oldest waiting pair waits for company (up to max_wait).
enum class BatchWait {
  kArriving,  // while another request is on its way to the queue (decoding, tokenising)
  kAlways,    // always, until the batch is full or max_wait has passed
};

/// How the worker batches.
struct BatchOptions {
  int max_batch = 32;                     // pairs per forward pass
  std::chrono::milliseconds max_wait{2};  // how long the oldest pair waits for company
  BatchWait wait = BatchWait::kArriving;  // when the oldest pair waits
  int queue = 1024;                       // pairs waiting at most; more is refused
  int bucket_tokens = 16;                 // pairs whose lengths round up to the same
                                          // multiple of this share a pass (1: one length)
};

/// The pairs of one request and, once the worker is done, their predictions.
class Ticket {
 public:
  /// Waits until every pair is predicted or `deadline` passes; false on the deadline (the
  /// ticket is then cancelled: its pairs not yet run are dropped).
  bool wait_until(Clock::time_point deadline);
  /// The predictions, in the request's order (after wait_until returned true).
  const std::vector<model::Prediction>& predictions() const { return predictions_; }
  /// An error the forward pass threw ("" for none).
  const std::string& error() const { return error_; }

 private:
  friend class Batcher;
  std::mutex mutex_;
  std::condition_variable done_cv_;
  std::vector<model::Prediction> predictions_;
  size_t remaining_ = 0;
  std::atomic<bool> cancelled_{false};
  std::string error_;
};

/// The worker and its queue.
class Batcher {
 public:
  /// A request on its way to the queue (decoding, tokenising): while any is, the oldest pair
  /// waits up to max_wait for company; when none is, it runs at once (a lone client pays no
  /// wait). Ends at submit() or when destroyed.
  class Arrival {
   public:
    explicit Arrival(Batcher& batcher);
    ~Arrival();
    Arrival(const Arrival&) = delete;
    Arrival& operator=(const Arrival&) = delete;

   private:
    friend class Batcher;
    void end();
    Batcher& batcher_;
    bool active_ = true;
  };

  Batcher(const BatchOptions& options, Metrics* metrics);
  ~Batcher();  // stop()

  /// Queues `pairs` (with their token lengths, `lengths[i]` for `pairs[i]`) for `model`;
  /// nullptr when the queue cannot take them all (the caller answers 503).
  std::shared_ptr<Ticket> submit(std::shared_ptr<ServedModel> model,
                                 std::vector<std::pair<std::string, std::string>> pairs,
                                 const std::vector<size_t>& lengths,
                                 Arrival* arrival = nullptr);

  /// Runs what is queued, then ends the worker; later submits are refused.
  void stop();

  /// Pairs waiting.
  long long depth() const;

 private:
  struct Job {
    std::shared_ptr<ServedModel> model;
    std::shared_ptr<Ticket> ticket;
    size_t index = 0;  // in the ticket
    std::pair<std::string, std::string> pair;
    size_t length = 0;
    Clock::time_point enqueued;
  };
  void run();
  // The jobs of the next batch (taken from the queue), or empty when it is time to stop.
  std::vector<Job> next_batch(std::unique_lock<std::mutex>& lock);
  void run_batch(std::vector<Job>& batch);

  BatchOptions options_;
  Metrics* metrics_;
  mutable std::mutex mutex_;
  std::condition_variable arrived_cv_;
  std::deque<Job> queue_;
  bool stopping_ = false;
  long long arriving_ = 0;  // Arrivals not yet ended
  std::thread worker_;
};

}  // namespace cohex::serve
