#pragma once
// The endpoints of `cohex serve` (serve/server.h runs them behind HTTP): each handler takes a
// request and fills a response; the route table, routes(), is the one list of what is served
// (and what openapi.json must describe).

#include <httplib.h>

#include <atomic>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "serve/batcher.h"
#include "serve/metrics.h"
#include "serve/model_slot.h"
#include "serve/request.h"
#include "serve/server.h"

namespace cohex::serve {

class Service;

/// One endpoint: method and path as served, whether it needs the API key (when a key file is
/// set), and its handler.
struct Route {
  const char* method;  // "GET" or "POST"
  const char* path;    // exact path
  bool needs_key;      // /v1/* when --api-key-file is set
  void (Service::*handler)(const httplib::Request&, httplib::Response&);
};

/// Every endpoint served, in the order openapi.json lists them.
const std::vector<Route>& routes();

/// The model, the batcher, the metrics and the handlers.
class Service {
 public:
  /// Loads the model folder (UserError when it does not load) and starts the batcher.
  explicit Service(const ServeOptions& options);

  void classify(const httplib::Request& req, httplib::Response& res);
  void explain(const httplib::Request& req, httplib::Response& res);
  void model_info(const httplib::Request& req, httplib::Response& res);
  void healthz(const httplib::Request& req, httplib::Response& res);
  void readyz(const httplib::Request& req, httplib::Response& res);
  void metrics(const httplib::Request& req, httplib::Response& res);
  void openapi(const httplib::Request& req, httplib::Response& res);
  void page(const httplib::Request& req, httplib::Response& res);  // GET /: serve/page.html
  void reload(const httplib::Request& req, httplib::Response& res);

  /// Runs `route`'s handler with the key check, the in-flight count and a 500 for anything
  /// thrown.
  void dispatch(const Route& route, const httplib::Request& req, httplib::Response& res);

  /// Loads the folder again and publishes it; "" on success, else why (the old model stays).
  std::string reload_model();

  /// readyz answers 503 from now on; finish() then ends the batcher once HTTP has stopped.
  void begin_drain() { draining_ = true; }
  void finish() { batcher_->stop(); }

  Metrics& metrics_registry() { return metrics_; }
  const ServeOptions& options() const { return options_; }

 private:
  bool key_ok(const httplib::Request& req) const;

  ServeOptions options_;
  DecodeLimits limits_;
  Metrics metrics_;
  ModelSlot slot_;
  std::unique_ptr<Batcher> batcher_;
  std::string key_digest_;  // sha256 of the API key; "" when no key file
  std::atomic<bool> draining_{false};
  std::atomic<long long> in_flight_{0};
  std::mutex reload_mutex_;
};

/// Sets `res` to {"error": error, "field": field or null} with `status`.
void send_error(httplib::Response& res,
                int status,
                const std::string& error,
                const std::string& field = "");

}  // namespace cohex::serve
