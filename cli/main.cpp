// The `cohex` command line: global flags, then one subcommand (see cli/commands.h).

#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>

#include "cli/commands.h"
#include "core/error.h"
#include "core/progress.h"
#include "core/run_info.h"
#include "model/runtime.h"

int main(int argc, char** argv) {
  cohex::model::configure_allocator();
  CLI::App app{
      "cohex: coherence assessment of multimodal explanations of robot failures\n"
      "(Pramanick & Rossi, IROS 2024). Run `cohex <command> --help` for details."};
  app.require_subcommand(1);
  app.set_version_flag("--version",
                       std::string("cohex ") + cohex::version() + " (" + cohex::git_commit() + ")");
  int threads = 0;
  bool quiet = false;
  app.add_option("--threads", threads, "LibTorch intra-op threads (0 = all cores)")
      ->check(CLI::NonNegativeNumber);
  app.add_flag("-q,--quiet", quiet, "no progress output on stderr");
  app.parse_complete_callback([&] {
    cohex::Progress::set_quiet(quiet);
    cohex::model::set_threads(threads);
  });

  // Subcommands, in the order `cohex --help` lists them.
  cohex::cli::add_split_command(app);
  cohex::cli::add_data_command(app);
  cohex::cli::add_datagen_command(app);
  cohex::cli::add_explain_command(app);
  cohex::cli::add_tokenize_command(app);
  cohex::cli::add_predict_command(app);
  cohex::cli::add_eval_command(app);
  cohex::cli::add_train_command(app);
  cohex::cli::add_export_command(app);
  cohex::cli::add_experiment_command(app);
  cohex::cli::add_quickstart_command(app);
  cohex::cli::add_bench_command(app);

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
  } catch (const cohex::UserError& e) {
    std::fprintf(stderr, "cohex: error: %s\n", e.what());
    return cohex::kExitUserError;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "cohex: internal error: %s\n", e.what());
    return 1;
  }
  return 0;
}
