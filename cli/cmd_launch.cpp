// `cohex launch`: N ranks of a cohex command on this host (core/launch.h), for users without
// torchrun.

#include <cstdio>
#include <cstdlib>
#include <memory>

#include "cli/commands.h"
#include "core/launch.h"

namespace cohex::cli {

void add_launch_command(CLI::App& app) {
  auto opts = std::make_shared<LaunchOptions>();
  auto* sub = app.add_subcommand(
      "launch",
      "Start N ranks of a data-parallel cohex command on this host, as torchrun does: "
      "`cohex launch --nproc 2 -- train --config FILE`. Each rank gets RANK, WORLD_SIZE, "
      "LOCAL_RANK, LOCAL_WORLD_SIZE, MASTER_ADDR=127.0.0.1 and a free MASTER_PORT; its output "
      "lines are prefixed \"[rank r]\"; SIGINT/SIGTERM are forwarded to every rank; when one rank "
      "fails the others are stopped, and the launcher exits with the failing rank's status");
  sub->add_option("--nproc", opts->nproc, "ranks to start (default 2)")
      ->check(number_in_range(1, 1024));
  sub->add_option("--threads-per-proc", opts->threads_per_proc,
                  "LibTorch threads of each rank (passed as --threads; default: each rank's "
                  "config or all cores)")
      ->check(non_negative_number());
  sub->add_option("--port", opts->port, "MASTER_PORT (default: a free port)")
      ->check(number_in_range(0, 65535));
  sub->add_flag("--no-cohex", opts->raw_command,
                "run the command after -- as a program (with its arguments), not as a cohex "
                "subcommand (torchrun's --no-python)");
  sub->add_option("command", opts->args,
                  "after --: the cohex subcommand and its arguments, e.g. -- train --config FILE")
      ->required();
  sub->callback([opts] {
    const int status = launch_ranks(*opts);
    std::fflush(stderr);
    if (status != 0) std::exit(status);
  });
}

}  // namespace cohex::cli
