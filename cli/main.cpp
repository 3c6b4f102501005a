// The `cohex` command line: global flags, then one subcommand (see cli/commands.h).

#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <set>
#include <string>

#include "cli/commands.h"
#include "core/error.h"
#include "core/interrupt.h"
#include "core/progress.h"
#include "core/run_info.h"
#include "model/runtime.h"

namespace {

// LibTorch's elementwise kernels run on OpenMP threads while its matmuls run on OpenBLAS's own
// pthreads, both as many as the machine's cores. libgomp's idle threads spin by default, so
// after every parallel region they compete with OpenBLAS for the cores (and OpenBLAS's yielding
// workers with them): `perf` showed 18% of a DeBERTa-v3-base forward in libgomp's spin loop and
// 13% in sched_yield, and the forward took 2.41 s instead of 1.41 s with OMP_WAIT_POLICY=PASSIVE
// (issue 8, 2-core machine). libgomp reads the policy only once, in its ELF constructor, which
// runs before main (and after libc resets the environment, so not even .preinit_array can set
// it). So a command that runs a model re-executes itself once with the policy set; a value the
// user chose is kept, and a failed exec just continues with libgomp's default.
void ensure_passive_openmp_wait(int argc, char** argv) {
  if (std::getenv("OMP_WAIT_POLICY") != nullptr) return;
  static const std::set<std::string> kModelCommands = {"bench",   "train",      "pretrain",
                                                       "predict", "eval",       "experiment",
                                                       "recipe",  "quickstart", "explain"};
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--threads") {
      ++i;  // its value
      continue;
    }
    if (!arg.empty() && arg[0] == '-') continue;  // -q, --quiet, --threads=N, --help, ...
    if (kModelCommands.count(arg) == 0) return;   // the subcommand
    setenv("OMP_WAIT_POLICY", "PASSIVE", /*overwrite=*/0);
    execv("/proc/self/exe", argv);
    return;  // exec failed: run as we are
  }
}

}  // namespace

namespace cohex::cli {

CLI::Option* add_force_flag(CLI::App* sub, bool* force, const char* folder) {
  return sub->add_flag("--force", *force,
                       std::string("replace ") + folder +
                           " even when it holds files that are not this command's earlier "
                           "output (never the working directory, a folder above it or a folder "
                           "holding an input)");
}

}  // namespace cohex::cli

int main(int argc, char** argv) {
  ensure_passive_openmp_wait(argc, argv);
  cohex::model::configure_allocator();
  CLI::App app{
      "cohex: coherence assessment of multimodal explanations of robot failures\n"
      "(Pramanick & Rossi, IROS 2024). Run `cohex <command> --help` for details."};
  app.require_subcommand(1);
  // Global flags are accepted after the subcommand too (`cohex predict ... --threads 1 -q`): a
  // subcommand passes the options it does not know to the main app.
  app.fallthrough();
  app.set_version_flag("--version",
                       std::string("cohex ") + cohex::version() + " (" + cohex::git_commit() + ")");
  int threads = 0;
  bool quiet = false;
  app.add_option("--threads", threads, "LibTorch intra-op threads (0 = all cores)")
      ->check(CLI::NonNegativeNumber);
  app.add_flag("-q,--quiet", quiet,
               "no progress bars or status lines on stderr: only errors, warnings and the result");
  app.parse_complete_callback([&] {
    cohex::Progress::set_quiet(quiet);
    cohex::model::set_threads(threads);
  });

  // Subcommands, in the order `cohex --help` lists them.
  cohex::cli::add_split_command(app);
  cohex::cli::add_data_command(app);
  cohex::cli::add_datagen_command(app);
  cohex::cli::add_rules_command(app);
  cohex::cli::add_explain_command(app);
  cohex::cli::add_tokenize_command(app);
  cohex::cli::add_predict_command(app);
  cohex::cli::add_eval_command(app);
  cohex::cli::add_vocab_command(app);
  cohex::cli::add_pretrain_command(app);
  cohex::cli::add_train_command(app);
  cohex::cli::add_export_command(app);
  cohex::cli::add_experiment_command(app);
  cohex::cli::add_recipe_command(app);
  cohex::cli::add_quickstart_command(app);
  cohex::cli::add_report_command(app);
  cohex::cli::add_bench_command(app);
  cohex::cli::add_launch_command(app);

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return cohex::kExitUserError;
  } catch (const cohex::Interrupted& e) {
    // A safe stop (core/interrupt.h): the message says what is on disk and how to go on.
    std::fprintf(stderr, "cohex: interrupted: %s\n", e.what());
    return e.exit_code();
  } catch (const cohex::UserError& e) {
    std::fprintf(stderr, "cohex: error: %s\n", e.what());
    return cohex::kExitUserError;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "cohex: internal error: %s\n", e.what());
    return 1;
  }
  return 0;
}
