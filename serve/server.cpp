#include "serve/server.h"

#include <fmt/format.h>
#include <signal.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <cstring>
#include <mutex>
#include <stdexcept>
#include <thread>

#include "core/error.h"
#include "core/progress.h"
#include "serve/service.h"

namespace cohex::serve {

namespace {

// When the request being served on this thread arrived (set before routing).
thread_local Clock::time_point t_request_start{};

void check_options(const ServeOptions& o) {
  auto positive = [](int v, const char* flag) {
    if (v < 1) throw UserError(fmt::format("cohex serve: {} must be at least 1 (got {})", flag, v));
  };
  if (o.model.empty()) throw UserError("cohex serve: --model is required");
  positive(o.max_batch, "--max-batch");
  positive(o.queue, "--queue");
  positive(o.deadline_ms, "--deadline-ms");
  positive(o.max_pairs, "--max-pairs");
  positive(o.http_threads, "--http-threads");
  positive(o.bucket_tokens, "--bucket-tokens");
  if (o.max_wait_ms < 0) throw UserError("cohex serve: --max-wait-ms must be 0 or more");
  if (o.max_body_bytes < 1) throw UserError("cohex serve: --max-body-bytes must be at least 1");
  if (o.port < 0 || o.port > 65535) throw UserError("cohex serve: --port must be 0 to 65535");
  if (o.drain_s < 0) throw UserError("cohex serve: --drain-s must be 0 or more");
  if (o.max_length != 0 && o.max_length < 8) {
    throw UserError("cohex serve: --max-length must be 0 (no truncation) or at least 8");
  }
  if (o.max_pairs > o.queue) {
    throw UserError(fmt::format(
        "cohex serve: --max-pairs {} exceeds --queue {}: such a request could never be queued",
        o.max_pairs, o.queue));
  }
}

// The endpoint label of a request: its route's path, or "other" (so that scanners probing
// random paths cannot grow the metrics without bound).
std::string endpoint_of(const httplib::Request& req) {
  for (const Route& r : routes()) {
    if (req.path == r.path && req.method == r.method) return r.path;
  }
  return "other";
}

void configure_http(httplib::Server& http, Service& service) {
  const ServeOptions& o = service.options();
  const size_t threads = static_cast<size_t>(o.http_threads);
  http.new_task_queue = [threads] { return new httplib::ThreadPool(threads); };
  http.set_payload_max_length(o.max_body_bytes);
  // An idle keep-alive connection is dropped after 2 s, so that a drain does not wait for it.
  http.set_keep_alive_timeout(2);
  http.set_keep_alive_max_count(100000);
  http.set_read_timeout(10);
  http.set_write_timeout(10);
  http.set_tcp_nodelay(true);
  http.set_pre_routing_handler([](const httplib::Request&, httplib::Response&) {
    t_request_start = Clock::now();
    return httplib::Server::HandlerResponse::Unhandled;
  });
  Metrics* metrics = &service.metrics_registry();
  http.set_logger([metrics](const httplib::Request& req, const httplib::Response& res) {
    // A body refused before routing (413) has no start time: counted, not timed.
    const double seconds =
        t_request_start == Clock::time_point{}
            ? 0.0
            : std::chrono::duration<double>(Clock::now() - t_request_start).count();
    t_request_start = Clock::time_point{};
    metrics->record_request(endpoint_of(req), res.status, seconds);
  });
  const size_t max_body = o.max_body_bytes;
  http.set_error_handler([max_body](const httplib::Request& req, httplib::Response& res) {
    if (!res.body.empty()) return;  // a handler's own error body
    if (res.status == 413 &&
        req.get_header_value("Content-Type") == "application/x-www-form-urlencoded") {
      // cpp-httplib parses such a body as a form and refuses one over 8192 bytes.
      send_error(res, 413,
                 "request: a body sent as application/x-www-form-urlencoded is limited to 8192 "
                 "bytes; send it with \"Content-Type: application/json\"");
    } else if (res.status == 413) {
      send_error(res, 413,
                 fmt::format("request: the body is larger than the server's {} bytes "
                             "(--max-body-bytes)",
                             max_body));
    } else if (res.status == 400 && !req.has_header("Content-Length") &&
               !req.has_header("Transfer-Encoding")) {
      send_error(res, 400,
                 fmt::format("request: {} {} needs a Content-Length header, even for an empty "
                             "body (curl: -d '')",
                             req.method, req.path));
    } else if (res.status == 404) {
      send_error(res, 404,
                 fmt::format("no endpoint {} {}; /openapi.json lists them", req.method, req.path));
    } else {
      send_error(res, res.status, fmt::format("HTTP {}", res.status));
    }
  });
  http.set_exception_handler(
      [](const httplib::Request&, httplib::Response& res, std::exception_ptr ep) {
        std::string what = "unknown exception";
        try {
          if (ep) std::rethrow_exception(ep);
        } catch (const std::exception& e) {
          what = e.what();
        } catch (...) {
        }
        send_error(res, 500, "internal error: " + what);
      });
  for (const Route& route : routes()) {
    auto handler = [&service, &route](const httplib::Request& req, httplib::Response& res) {
      service.dispatch(route, req, res);
    };
    if (std::strcmp(route.method, "GET") == 0) {
      http.Get(route.path, handler);
    } else {
      http.Post(route.path, handler);
    }
  }
}

// SIGTERM, SIGINT and SIGHUP become bytes on a pipe that one thread reads: a handler rather than
// sigwait, because OpenBLAS starts its threads before main, with no signal blocked, and a
// process-directed signal may land on any of them.
int g_signal_pipe[2] = {-1, -1};

void on_lifecycle_signal(int sig) {
  const int saved = errno;
  const unsigned char byte = static_cast<unsigned char>(sig);
  [[maybe_unused]] const ssize_t n = write(g_signal_pipe[1], &byte, 1);
  errno = saved;
}

void install_signal_handlers() {
  if (pipe(g_signal_pipe) != 0) throw std::runtime_error("cohex serve: pipe() failed");
  struct sigaction sa {};
  sa.sa_handler = on_lifecycle_signal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = SA_RESTART;
  for (int sig : {SIGTERM, SIGINT, SIGHUP}) sigaction(sig, &sa, nullptr);
}

// The next signal from the pipe (0 when the pipe is closed).
int next_signal() {
  unsigned char byte = 0;
  while (true) {
    const ssize_t n = read(g_signal_pipe[0], &byte, 1);
    if (n == 1) return byte;
    if (n < 0 && errno == EINTR) continue;
    return 0;
  }
}

// Binds host:port; returns the port bound.
int bind_http(httplib::Server& http, const ServeOptions& o) {
  if (o.port == 0) {
    const int port = http.bind_to_any_port(o.host);
    if (port > 0) return port;
  } else if (http.bind_to_port(o.host, o.port)) {
    return o.port;
  }
  throw UserError(
      fmt::format("cohex serve: cannot listen on {}:{}: {}", o.host, o.port, std::strerror(errno)));
}

}  // namespace

int run_serve(const ServeOptions& options) {
  check_options(options);
  install_signal_handlers();
  Progress::set_quiet(true);  // each forward pass is a predict() call: no progress lines
  Service service(options);
  httplib::Server http;
  configure_http(http, service);
  const int port = bind_http(http, options);

  std::mutex mutex;
  std::condition_variable finished_cv;
  bool finished = false;
  std::thread signal_thread([&] {
    while (true) {
      const int sig = next_signal();
      if (sig == SIGHUP) {
        service.reload_model();
        continue;
      }
      std::unique_lock<std::mutex> lock(mutex);
      if (finished) return;  // the server ended by itself (listen failed)
      break;
    }
    std::fprintf(stderr, "cohex serve: draining (at most %g s)\n", options.drain_s);
    service.begin_drain();
    http.stop();
    std::unique_lock<std::mutex> lock(mutex);
    const auto limit = std::chrono::duration<double>(options.drain_s);
    if (!finished_cv.wait_for(lock, limit, [&] { return finished; })) {
      std::fprintf(stderr, "cohex serve: requests still open after --drain-s %g s; exiting\n",
                   options.drain_s);
      std::fflush(stderr);
      _exit(1);
    }
  });

  std::printf("cohex serve: listening on http://%s:%d\n", options.host.c_str(), port);
  std::fflush(stdout);
  const bool listened = http.listen_after_bind();
  service.finish();  // HTTP has stopped: nothing more is submitted
  {
    std::lock_guard<std::mutex> lock(mutex);
    finished = true;
  }
  finished_cv.notify_all();
  if (!listened) on_lifecycle_signal(SIGTERM);  // wakes the signal thread, which sees finished
  signal_thread.join();
  std::fprintf(stderr, "cohex serve: stopped\n");
  return listened ? 0 : 1;
}

}  // namespace cohex::serve
