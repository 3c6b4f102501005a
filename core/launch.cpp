#include "core/launch.h"

#include <arpa/inet.h>
#include <fcntl.h>
#include <fmt/format.h>
#include <netinet/in.h>
#include <poll.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "core/error.h"

namespace cohex {

namespace {

volatile sig_atomic_t g_forward_signal = 0;

void remember_signal(int sig) { g_forward_signal = sig; }

// A port that is free on 127.0.0.1 now (the kernel's choice for port 0); rank 0's TCPStore
// binds it a moment later, as torchrun's standalone mode does.
int free_port() {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  if (fd < 0) throw UserError(std::string("cohex launch: socket: ") + std::strerror(errno));
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  addr.sin_port = 0;
  socklen_t len = sizeof(addr);
  if (::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)) != 0 ||
      ::getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &len) != 0) {
    ::close(fd);
    throw UserError(std::string("cohex launch: no free port on 127.0.0.1: ") +
                    std::strerror(errno));
  }
  ::close(fd);
  return ntohs(addr.sin_port);
}

struct Rank {
  pid_t pid = -1;
  int out = -1;         // read end of the rank's stdout+stderr
  std::string pending;  // a line not yet ended
  bool running = true;
  int status = 0;  // the exit status, as the launcher reports it
};

void flush_lines(Rank& r, int index, bool all) {
  size_t start = 0;
  for (size_t nl; (nl = r.pending.find('\n', start)) != std::string::npos; start = nl + 1) {
    std::fprintf(stderr, "[rank %d] %.*s\n", index, static_cast<int>(nl - start),
                 r.pending.data() + start);
  }
  r.pending.erase(0, start);
  if (all && !r.pending.empty()) {
    std::fprintf(stderr, "[rank %d] %s\n", index, r.pending.c_str());
    r.pending.clear();
  }
}

// Appends what the rank's pipe holds now to its pending text; at end of file closes the pipe.
// Then prints the complete lines (all of them once the pipe is closed).
void drain(Rank& r, int index) {
  char buf[4096];
  for (;;) {
    const ssize_t got = ::read(r.out, buf, sizeof(buf));
    if (got > 0) {
      r.pending.append(buf, static_cast<size_t>(got));
      continue;
    }
    if (got == 0) {
      ::close(r.out);
      r.out = -1;
    }
    break;
  }
  flush_lines(r, index, r.out < 0);
}

// The command each rank runs: this binary (with --threads N) and the arguments, or the
// arguments alone (raw_command).
std::vector<std::string> rank_argv(const LaunchOptions& o) {
  std::vector<std::string> argv;
  if (!o.raw_command) {
    argv.push_back("/proc/self/exe");
    if (o.threads_per_proc > 0) {
      argv.push_back("--threads");
      argv.push_back(std::to_string(o.threads_per_proc));
    }
  }
  argv.insert(argv.end(), o.args.begin(), o.args.end());
  char self[4096];
  const ssize_t n = ::readlink("/proc/self/exe", self, sizeof(self) - 1);
  if (!o.raw_command && n > 0) argv[0] = std::string(self, static_cast<size_t>(n));
  return argv;
}

// Forks rank `index` of `world` with torchrun's environment, its stdout and stderr into a
// non-blocking pipe the launcher reads.
Rank start_rank(int index, int world, int port, const std::vector<std::string>& argv) {
  int fds[2];
  if (::pipe(fds) != 0) throw UserError(std::string("cohex launch: pipe: ") + strerror(errno));
  const pid_t pid = ::fork();
  if (pid < 0) throw UserError(std::string("cohex launch: fork: ") + std::strerror(errno));
  if (pid == 0) {
    ::dup2(fds[1], STDOUT_FILENO);
    ::dup2(fds[1], STDERR_FILENO);
    ::close(fds[0]);
    ::close(fds[1]);
    ::signal(SIGINT, SIG_DFL);
    ::signal(SIGTERM, SIG_DFL);
    ::setenv("RANK", std::to_string(index).c_str(), 1);
    ::setenv("LOCAL_RANK", std::to_string(index).c_str(), 1);
    ::setenv("WORLD_SIZE", std::to_string(world).c_str(), 1);
    ::setenv("LOCAL_WORLD_SIZE", std::to_string(world).c_str(), 1);
    ::setenv("MASTER_ADDR", "127.0.0.1", 1);
    ::setenv("MASTER_PORT", std::to_string(port).c_str(), 1);
    std::vector<char*> cargs;
    for (auto& a : argv) cargs.push_back(const_cast<char*>(a.c_str()));
    cargs.push_back(nullptr);
    ::execvp(cargs[0], cargs.data());
    std::fprintf(stderr, "cohex launch: cannot run %s: %s\n", cargs[0], std::strerror(errno));
    ::_exit(127);
  }
  ::close(fds[1]);
  ::fcntl(fds[0], F_SETFL, O_NONBLOCK);
  Rank rank;
  rank.pid = pid;
  rank.out = fds[0];
  return rank;
}

// Watches the started ranks: prints their lines, forwards SIGINT/SIGTERM, stops the others when
// one fails, and kills what is still running `grace_s` after a stop.
class Supervisor {
 public:
  Supervisor(std::vector<Rank> ranks, double grace_s)
      : ranks_(std::move(ranks)), grace_s_(grace_s) {}

  /// Runs until every rank has exited; returns the first non-zero exit status (0 when none).
  int run() {
    for (;;) {
      if (g_forward_signal) {
        stop_all(g_forward_signal);
        if (!stopping_) stop_at_ = std::chrono::steady_clock::now();
        stopping_ = true;
        g_forward_signal = 0;
      }
      print_output();
      const bool any_running = reap();
      if (!any_running) {
        drain_remaining();
        return result_;
      }
      if (stopping_ &&
          std::chrono::duration<double>(std::chrono::steady_clock::now() - stop_at_).count() >
              grace_s_) {
        stop_all(SIGKILL);
      }
    }
  }

 private:
  void stop_all(int sig) {
    for (auto& r : ranks_) {
      if (r.running) ::kill(r.pid, sig);
    }
  }

  // Waits up to 100 ms for output, then prints the complete lines of every rank.
  void print_output() {
    std::vector<pollfd> fds;
    for (auto& r : ranks_) {
      if (r.out >= 0) fds.push_back({r.out, POLLIN, 0});
    }
    if (!fds.empty()) ::poll(fds.data(), fds.size(), 100);
    for (size_t i = 0; i < ranks_.size(); ++i) {
      if (ranks_[i].out >= 0) drain(ranks_[i], static_cast<int>(i));
    }
  }

  // Collects the ranks that exited; the first failure stops the others. Returns whether any
  // rank is still running.
  bool reap() {
    bool any_running = false;
    for (size_t i = 0; i < ranks_.size(); ++i) {
      Rank& r = ranks_[i];
      if (!r.running) continue;
      int st = 0;
      const pid_t done = ::waitpid(r.pid, &st, WNOHANG);
      if (done == 0) {
        any_running = true;
        continue;
      }
      r.running = false;
      r.status = WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
      if (r.status != 0 && result_ == 0) {
        result_ = r.status;
        if (!stopping_) {
          std::fprintf(stderr,
                       "cohex launch: rank %zu exited with status %d; stopping the other ranks\n",
                       i, r.status);
          stop_all(SIGTERM);
          stopping_ = true;
          stop_at_ = std::chrono::steady_clock::now();
        }
      }
    }
    return any_running;
  }

  // Every rank has exited: take what is left in the pipes and close them (a program a rank
  // started may still hold its end open).
  void drain_remaining() {
    for (size_t i = 0; i < ranks_.size(); ++i) {
      Rank& r = ranks_[i];
      if (r.out < 0) continue;
      drain(r, static_cast<int>(i));
      if (r.out >= 0) {
        ::close(r.out);
        r.out = -1;
        flush_lines(r, static_cast<int>(i), true);
      }
    }
  }

  std::vector<Rank> ranks_;
  double grace_s_;
  int result_ = 0;
  bool stopping_ = false;
  std::chrono::steady_clock::time_point stop_at_;
};

}  // namespace

int launch_ranks(const LaunchOptions& o) {
  if (o.nproc < 1) throw UserError("cohex launch: --nproc must be at least 1");
  if (o.args.empty()) {
    throw UserError(
        "cohex launch: give the command after --, e.g. `cohex launch --nproc 2 -- "
        "train --config FILE`");
  }
  const int port = o.port > 0 ? o.port : free_port();
  const std::vector<std::string> argv = rank_argv(o);

  struct sigaction sa {};
  sa.sa_handler = remember_signal;
  sigemptyset(&sa.sa_mask);
  struct sigaction old_int {
  }, old_term{};
  ::sigaction(SIGINT, &sa, &old_int);
  ::sigaction(SIGTERM, &sa, &old_term);

  std::vector<Rank> ranks;
  for (int r = 0; r < o.nproc; ++r) ranks.push_back(start_rank(r, o.nproc, port, argv));
  const int result = Supervisor(std::move(ranks), o.grace_s).run();
  ::sigaction(SIGINT, &old_int, nullptr);
  ::sigaction(SIGTERM, &old_term, nullptr);
  return result;
}

}  // namespace cohex
