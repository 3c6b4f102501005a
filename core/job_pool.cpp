#include "core/job_pool.h"

#include <fcntl.h>
#include <fmt/format.h>
#include <signal.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <deque>
#include <fstream>

#include "core/error.h"
#include "core/interrupt.h"

namespace cohex {

namespace {

using Clock = std::chrono::steady_clock;

struct Running {
  size_t index = 0;
  pid_t pid = -1;
  Clock::time_point start;
};

pid_t start_job(const Job& job) {
  if (job.argv.empty()) throw UserError("run_jobs: a job without a command");
  const int log = ::open(job.log.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
  if (log < 0) {
    throw UserError("cannot open the job log " + job.log + ": " + std::strerror(errno));
  }
  std::vector<char*> args;
  for (const auto& a : job.argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  const pid_t pid = ::fork();
  if (pid < 0) {
    ::close(log);
    throw UserError(std::string("cannot start a job (fork): ") + std::strerror(errno));
  }
  if (pid == 0) {
    // Only async-signal-safe calls until exec.
    ::setpgid(0, 0);
    ::dup2(log, STDOUT_FILENO);
    ::dup2(log, STDERR_FILENO);
    ::signal(SIGINT, SIG_DFL);
    ::signal(SIGTERM, SIG_DFL);
    ::execvp(args[0], args.data());
    const char* what = "run_jobs: cannot run the job's program\n";
    ssize_t ignored = ::write(STDERR_FILENO, what, std::strlen(what));
    (void)ignored;
    ::_exit(127);
  }
  ::setpgid(pid, pid);  // also here, so that a signal sent right after fork finds the group
  ::close(log);
  return pid;
}

int exit_status(int st) { return WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st); }

}  // namespace

std::vector<JobResult> run_jobs(const std::vector<Job>& jobs,
                                int parallel,
                                const std::function<void(size_t)>& on_start,
                                const std::function<void(size_t, const JobResult&)>& on_done) {
  if (parallel < 1 || parallel > kMaxParallelJobs) {
    throw UserError(
        fmt::format("run_jobs: {} jobs at once; give 1 to {}", parallel, kMaxParallelJobs));
  }
  std::vector<JobResult> results(jobs.size());
  std::deque<Running> running;
  size_t next = 0;
  bool failed = false;
  int forwarded = 0;
  // An error here (a log that cannot be opened, a callback that throws) must not leave jobs
  // running unwatched: they are stopped (SIGTERM: a training stops at its next checkpoint) and
  // waited for before the error goes on.
  struct StopOnError {
    std::deque<Running>* running;
    ~StopOnError() {
      for (const auto& r : *running) ::kill(-r.pid, SIGTERM);
      for (const auto& r : *running) {
        ::waitpid(r.pid, nullptr, 0);
        remove_interrupt_group(r.pid);
      }
    }
  } stop_on_error{&running};
  while (next < jobs.size() || !running.empty()) {
    const int sig = pending_interrupt();
    if (sig != 0 && forwarded == 0) {
      for (const auto& r : running) ::kill(-r.pid, sig);
      forwarded = sig;
    }
    while (!failed && forwarded == 0 && next < jobs.size() &&
           running.size() < static_cast<size_t>(parallel)) {
      Running r;
      r.index = next;
      r.start = Clock::now();
      if (on_start) on_start(next);
      r.pid = start_job(jobs[next]);
      // A second signal kills this process at once (core/interrupt.h); it kills the job too.
      add_interrupt_group(r.pid);
      results[next].started = true;
      running.push_back(r);
      ++next;
    }
    if ((failed || forwarded != 0) && running.empty()) break;
    bool reaped = false;
    for (auto it = running.begin(); it != running.end();) {
      int st = 0;
      const pid_t done = ::waitpid(it->pid, &st, WNOHANG);
      if (done != it->pid) {
        ++it;
        continue;
      }
      JobResult& res = results[it->index];
      res.status = exit_status(st);
      res.seconds = std::chrono::duration<double>(Clock::now() - it->start).count();
      failed |= res.status != 0 && forwarded == 0;
      const size_t index = it->index;
      remove_interrupt_group(it->pid);
      it = running.erase(it);
      reaped = true;
      if (on_done) on_done(index, res);
    }
    if (!reaped) {
      // A signal cuts the sleep short, so an interrupt is passed on at once.
      const timespec pause{0, 50 * 1000 * 1000};
      ::nanosleep(&pause, nullptr);
    }
  }
  return results;
}

std::string self_executable() {
  char self[4096];
  const ssize_t n = ::readlink("/proc/self/exe", self, sizeof(self) - 1);
  if (n <= 0) throw UserError("cannot find the running executable (/proc/self/exe)");
  return std::string(self, static_cast<size_t>(n));
}

std::string tail_of_file(const std::string& path, int max_lines) {
  std::ifstream in(path);
  if (!in) return "";
  std::deque<std::string> lines;
  for (std::string line; std::getline(in, line);) {
    // A progress bar redraws its line with '\r': keep what the line ended as.
    while (!line.empty() && line.back() == '\r') line.pop_back();
    const size_t cr = line.rfind('\r');
    if (cr != std::string::npos) line = line.substr(cr + 1);
    lines.push_back(line);
    if (static_cast<int>(lines.size()) > max_lines) lines.pop_front();
  }
  std::string out;
  for (const auto& l : lines) out += l + "\n";
  return out;
}

}  // namespace cohex
