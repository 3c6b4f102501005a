#pragma once
// `cohex launch`: a one-host launcher for users without torchrun. It starts N ranks
// of a command on 127.0.0.1 with torchrun's environment variables (RANK, WORLD_SIZE, LOCAL_RANK,
// LOCAL_WORLD_SIZE, MASTER_ADDR, MASTER_PORT on a free port), prefixes each rank's output lines
// with "[rank r] ", forwards SIGINT/SIGTERM to every rank, and when one rank fails stops the
// others (SIGTERM, then SIGKILL after a grace period), as torchrun's elastic agent does.

#include <string>
#include <vector>

namespace cohex {

/// What to launch.
struct LaunchOptions {
  int nproc = 2;                  // ranks to start
  int threads_per_proc = 0;       // > 0: pass `--threads T` to each cohex rank
  std::vector<std::string> args;  // the command: a cohex subcommand and its arguments, or (with
                                  // raw_command) a program and its arguments
  bool raw_command = false;       // run args as a program, not as a cohex subcommand
  int port = 0;                   // MASTER_PORT; 0 = a free port chosen on 127.0.0.1
  double grace_s = 10.0;          // SIGTERM → SIGKILL delay when stopping the other ranks
};

/// Runs the ranks to the end and returns the launcher's exit status: 0 when every rank exited
/// 0; else the status of the first rank that failed (128 + signal for a rank killed by one).
/// UserError for bad options (nproc < 1, no command).
int launch_ranks(const LaunchOptions& options);

}  // namespace cohex
