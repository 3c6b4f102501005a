#pragma once
// `cohex serve`: a model folder behind HTTP (docs/serve.md). JSON in and out; concurrent
// classify requests share forward passes (serve/batcher.h); bounded queue, deadlines, body
// and pair limits; SIGTERM/SIGINT drain; SIGHUP or POST /v1/admin/reload swaps in a fresh load
// of the folder, keeping the old model when the new one fails to load.

#include <cstddef>
#include <string>

#include "serve/batcher.h"

namespace cohex::serve {

/// What `cohex serve` was asked to do.
struct ServeOptions {
  std::string model;               // Hugging Face model folder (loaded again on reload)
  std::string host = "127.0.0.1";  // address to bind; loopback unless told otherwise
  int port = 8080;                 // 0: any free port (the one bound is printed)
  int max_batch = 32;              // pairs per forward pass (1: no batching)
  int max_wait_ms = 2;             // how long a pair waits for others to share its pass
  BatchWait batch_wait = BatchWait::kArriving;  // when a pair waits max_wait_ms for company
  int bucket_tokens = 16;           // pairs share a pass when their token lengths round up
                                    // to the same multiple of this (1: equal lengths only)
  int queue = 1024;                 // pairs waiting for the model at most; more: 503
  int deadline_ms = 10000;          // a request not answered by then: 504
  size_t max_body_bytes = 1 << 20;  // larger bodies: 413
  int max_pairs = 64;               // pairs per classify request; more: 413
  int max_length = 512;             // truncation length in tokens, as `cohex predict`
  std::string api_key_file;         // when set, /v1/* needs its key (401 otherwise)
  double drain_s = 30;              // SIGTERM/SIGINT: answer what was accepted within this
  int http_threads = 64;            // connections served at once (keep-alive holds one)
};

/// Loads the model, binds, prints "cohex serve: listening on http://HOST:PORT" on stdout and
/// serves until SIGTERM or SIGINT, then drains. Returns the exit status: 0 after a drain that
/// finished within drain_s. UserError (exit 2) on bad options, a model folder that does not
/// load, an unreadable key file or an address that cannot be bound.
int run_serve(const ServeOptions& options);

}  // namespace cohex::serve
