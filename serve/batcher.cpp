#include "serve/batcher.h"

#include <algorithm>
#include <exception>

namespace cohex::serve {

bool Ticket::wait_until(Clock::time_point deadline) {
  std::unique_lock<std::mutex> lock(mutex_);
  if (done_cv_.wait_until(lock, deadline, [this] { return remaining_ == 0; })) return true;
  cancelled_ = true;
  return false;
}

Batcher::Arrival::Arrival(Batcher& batcher) : batcher_(batcher) {
  std::lock_guard<std::mutex> lock(batcher_.mutex_);
  ++batcher_.arriving_;
}

Batcher::Arrival::~Arrival() {
  if (!active_) return;
  {
    std::lock_guard<std::mutex> lock(batcher_.mutex_);
    end();
  }
  batcher_.arrived_cv_.notify_one();  // a waiting pair may now run at once
}

void Batcher::Arrival::end() {
  if (active_) --batcher_.arriving_;
  active_ = false;
}

Batcher::Batcher(const BatchOptions& options, Metrics* metrics)
    : options_(options), metrics_(metrics) {
  worker_ = std::thread([this] { run(); });
}

Batcher::~Batcher() { stop(); }

void Batcher::stop() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stopping_ = true;
  }
  arrived_cv_.notify_all();
  if (worker_.joinable()) worker_.join();
}

long long Batcher::depth() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return static_cast<long long>(queue_.size());
}

std::shared_ptr<Ticket> Batcher::submit(std::shared_ptr<ServedModel> model,
                                        std::vector<std::pair<std::string, std::string>> pairs,
                                        const std::vector<size_t>& lengths,
                                        Arrival* arrival) {
  auto ticket = std::make_shared<Ticket>();
  ticket->predictions_.resize(pairs.size());
  ticket->remaining_ = pairs.size();
  const auto now = Clock::now();
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (arrival != nullptr) arrival->end();
    if (stopping_ || queue_.size() + pairs.size() > static_cast<size_t>(options_.queue)) {
      return nullptr;
    }
    for (size_t k = 0; k < pairs.size(); ++k) {
      queue_.push_back(Job{model, ticket, k, std::move(pairs[k]), lengths.at(k), now});
    }
    metrics_->set_queue_depth(static_cast<long long>(queue_.size()));
  }
  arrived_cv_.notify_one();
  return ticket;
}

std::vector<Batcher::Job> Batcher::next_batch(std::unique_lock<std::mutex>& lock) {
  const size_t max_batch = static_cast<size_t>(options_.max_batch);
  const size_t bucket = static_cast<size_t>(std::max(1, options_.bucket_tokens));
  auto same_group = [bucket](const Job& a, const Job& b) {
    return a.model == b.model &&
           (a.length + bucket - 1) / bucket == (b.length + bucket - 1) / bucket;
  };
  while (true) {
    // Pairs of requests that gave up (their deadline passed) are not run.
    while (!queue_.empty() && queue_.front().ticket->cancelled_) queue_.pop_front();
    if (queue_.empty()) {
      metrics_->set_queue_depth(0);
      if (stopping_) return {};
      arrived_cv_.wait(lock);
      continue;
    }
    const Job& head = queue_.front();
    size_t matching = 0;
    for (const Job& j : queue_) {
      if (same_group(j, head) && !j.ticket->cancelled_ && ++matching == max_batch) break;
    }
    const auto until = head.enqueued + options_.max_wait;
    if (matching < max_batch && !stopping_ &&
        (arriving_ > 0 || options_.wait == BatchWait::kAlways) && Clock::now() < until) {
      arrived_cv_.wait_until(lock, until);
      continue;
    }
    std::vector<Job> batch;
    std::deque<Job> rest;
    const Job first = head;
    for (Job& j : queue_) {
      if (batch.size() < max_batch && same_group(j, first) && !j.ticket->cancelled_) {
        batch.push_back(std::move(j));
      } else if (!j.ticket->cancelled_) {
        rest.push_back(std::move(j));
      }
    }
    queue_.swap(rest);
    metrics_->set_queue_depth(static_cast<long long>(queue_.size()));
    return batch;
  }
}

void Batcher::run_batch(std::vector<Job>& batch) {
  std::vector<std::pair<std::string, std::string>> pairs;
  pairs.reserve(batch.size());
  for (Job& j : batch) pairs.push_back(std::move(j.pair));
  ServedModel& served = *batch.front().model;
  model::PredictOptions options;
  options.batch_size = static_cast<int>(batch.size());
  options.max_length = served.max_length;
  std::vector<model::Prediction> predictions;
  std::string error;
  try {
    predictions = model::predict(*served.loaded.model, *served.loaded.tokenizer, pairs, options);
  } catch (const std::exception& e) {
    error = e.what();
  }
  metrics_->record_batch(static_cast<int>(batch.size()));
  for (size_t k = 0; k < batch.size(); ++k) {
    Ticket& t = *batch[k].ticket;
    {
      std::lock_guard<std::mutex> lock(t.mutex_);
      if (error.empty()) {
        t.predictions_[batch[k].index] = std::move(predictions[k]);
      } else {
        t.error_ = error;
      }
      --t.remaining_;
    }
    t.done_cv_.notify_all();
  }
}

void Batcher::run() {
  std::unique_lock<std::mutex> lock(mutex_);
  while (true) {
    std::vector<Job> batch = next_batch(lock);
    if (batch.empty()) return;
    lock.unlock();
    run_batch(batch);
    batch.clear();  // the model snapshots are released outside the lock
    lock.lock();
  }
}

}  // namespace cohex::serve
