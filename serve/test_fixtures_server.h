#pragma once
// For the serve tests: `cohex serve` as a child process on a free loopback port (--port 0; the
// port is read from its first line on stdout), an HTTP client for it, signals, its exit.

#include <httplib.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <stdexcept>
#include <string>
#include <thread>

#include "core/file_util.h"
#include "core/json_fields.h"
#include "tests/testing.h"

namespace cohex::serve::testing {

/// The tiny DeBERTa-v3 fixture (labels entailment/neutral/contradiction).
inline std::filesystem::path tiny_model() {
  return cohex::testing::fixtures_dir() / "deberta-v3-tiny";
}

class ServerProcess {
 public:
  /// Starts `cohex serve --port 0 ARGS` (ARGS shell-quoted by the caller) and waits (at most
  /// 60 s) for its "listening on" line. Throws when it exits first.
  explicit ServerProcess(const std::string& args) {
    dir_ = cohex::testing::make_temp_dir("serve");
    int out[2];
    if (pipe(out) != 0) throw std::runtime_error("pipe");
    const std::string command = "exec " + cohex::testing::shell_quote(COHEX_BINARY) +
                                " serve --port 0 " + args + " 2>" +
                                cohex::testing::shell_quote((dir_ / "stderr").string());
    pid_ = fork();
    if (pid_ == 0) {
      dup2(out[1], 1);
      close(out[0]);
      close(out[1]);
      setpgid(0, 0);
      execl("/bin/sh", "sh", "-c", command.c_str(), static_cast<char*>(nullptr));
      _exit(127);
    }
    close(out[1]);
    stdout_ = out[0];
    std::string line;
    const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(60);
    while (line.find('\n') == std::string::npos && std::chrono::steady_clock::now() < until) {
      pollfd p{stdout_, POLLIN, 0};
      if (poll(&p, 1, 100) <= 0) continue;
      char buf[256];
      const ssize_t n = read(stdout_, buf, sizeof buf);
      if (n <= 0) break;
      line.append(buf, static_cast<size_t>(n));
    }
    const size_t colon = line.rfind(':');
    if (line.find("listening on") == std::string::npos || colon == std::string::npos) {
      throw std::runtime_error("cohex serve did not start: " + line + stderr_text());
    }
    port_ = std::atoi(line.c_str() + colon + 1);
  }

  ~ServerProcess() {
    if (pid_ > 0 && !exited_) {
      kill(pid_, SIGKILL);
      waitpid(pid_, nullptr, 0);
    }
    if (stdout_ >= 0) close(stdout_);
  }

  int port() const { return port_; }

  /// A client of the server (generous timeouts: the tests' machines are loaded).
  std::unique_ptr<httplib::Client> client() const {
    auto c = std::make_unique<httplib::Client>("127.0.0.1", port_);
    c->set_connection_timeout(10);
    c->set_read_timeout(60);
    c->set_write_timeout(60);
    return c;
  }

  void signal(int sig) const { kill(pid_, sig); }

  /// The exit status once the process exits within `seconds` (-1 on a timeout or a signal).
  int wait_exit(double seconds) {
    const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    while (std::chrono::steady_clock::now() < until) {
      int status = 0;
      if (waitpid(pid_, &status, WNOHANG) == pid_) {
        exited_ = true;
        return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return -1;
  }

  std::string stderr_text() const {
    std::error_code ec;
    return std::filesystem::exists(dir_ / "stderr", ec) ? read_file(dir_ / "stderr") : "";
  }

  const std::filesystem::path& dir() const { return dir_; }

 private:
  std::filesystem::path dir_;
  pid_t pid_ = -1;
  int stdout_ = -1;
  int port_ = 0;
  bool exited_ = false;
};

/// POSTs `body` as JSON; the response (status -1 when none came).
struct Reply {
  int status = -1;
  std::string body;
  Json json;  // body parsed, when it is JSON
  std::string retry_after;
};

inline Reply post_json(httplib::Client& client,
                       const std::string& path,
                       const std::string& body,
                       const httplib::Headers& headers = {}) {
  Reply r;
  auto res = client.Post(path.c_str(), headers, body, "application/json");
  if (!res) return r;
  r.status = res->status;
  r.body = res->body;
  r.json = Json::parse(res->body, nullptr, false);
  r.retry_after = res->get_header_value("Retry-After");
  return r;
}

inline Reply get(httplib::Client& client,
                 const std::string& path,
                 const httplib::Headers& headers = {}) {
  Reply r;
  auto res = client.Get(path.c_str(), headers);
  if (!res) return r;
  r.status = res->status;
  r.body = res->body;
  r.json = Json::parse(res->body, nullptr, false);
  return r;
}

/// The value of the sample `name` (e.g. `cohex_batch_size_count`) in a Prometheus exposition;
/// -1 when absent.
inline double metric_value(const std::string& exposition, const std::string& name) {
  size_t pos = 0;
  while ((pos = exposition.find(name + " ", pos)) != std::string::npos) {
    if (pos == 0 || exposition[pos - 1] == '\n') {
      return std::atof(exposition.c_str() + pos + name.size() + 1);
    }
    pos += name.size();
  }
  return -1;
}

}  // namespace cohex::serve::testing
