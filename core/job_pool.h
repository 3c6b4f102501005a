#pragma once
// Independent commands run side by side (`cohex experiment --jobs N`, `cohex recipe --jobs N`):
// the trainings of an experiment's seeds and systems share nothing but their inputs, so on a
// machine with several cores they can train at once, each a process of its own. Processes, not
// threads, because LibTorch's default generator and intra-op thread count are process-wide:
// every job then trains exactly as it would alone (same weights, bit for bit), which a thread
// could not promise.
//
// Each job's stdout and stderr go to its own log file (appended: a resumed training keeps the
// earlier part). The jobs run in their own process group, so a terminal's Ctrl-C reaches only
// this process, which passes the signal on exactly once: each job then stops at its next safe
// point (a training writes a checkpoint); a second signal kills this process and every running
// job at once.

#include <functional>
#include <string>
#include <vector>

#include "core/interrupt.h"

namespace cohex {

/// The most jobs run_jobs runs at once: each is a process group that a second Ctrl-C must reach
/// (core/interrupt.h), and the handler has that many slots. `--jobs` and a recipe's "jobs" are
/// checked against it.
constexpr int kMaxParallelJobs = kMaxInterruptGroups;

/// One command of run_jobs.
struct Job {
  std::vector<std::string> argv;  // program and arguments (argv[0] is looked up in PATH)
  std::string log;                // file that takes the job's stdout and stderr (appended)
};

/// How one job ended.
struct JobResult {
  bool started = false;  // false: not started (an earlier job failed, or a signal came first)
  int status = 0;        // exit status; 128 + N when killed by signal N
  double seconds = 0.0;  // wall time from start to exit
};

/// Runs `jobs` in order, at most `parallel` at once (1 to kMaxParallelJobs), to the end. When a job
/// fails (exit status ≠ 0), no further job starts and the running ones finish. When SIGINT or
/// SIGTERM is pending (core/interrupt.h: the caller holds an InterruptScope), no further job starts
/// and the signal is passed once to every running job, which are then waited for. `on_start` and
/// `on_done` (either may be empty) are called in this process with the job's index. Returns
/// every job's result, in the order given. UserError when a log cannot be opened or a process
/// cannot be started.
std::vector<JobResult> run_jobs(const std::vector<Job>& jobs,
                                int parallel,
                                const std::function<void(size_t)>& on_start = {},
                                const std::function<void(size_t, const JobResult&)>& on_done = {});

/// The path of the running executable (/proc/self/exe resolved), for jobs that run cohex again.
std::string self_executable();

/// The last `max_lines` lines of a text file ("" when it cannot be read), for error messages
/// that point at a job's log.
std::string tail_of_file(const std::string& path, int max_lines);

}  // namespace cohex
