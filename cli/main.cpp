// The `cohex` command line: global flags, then one subcommand (see cli/commands.h). The
// executable's main is cli/cohex_main.cpp; tests also run this from a fork server
// (tests/cohex_zygote.cpp).

#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <set>
#include <string>

#include "cli/commands.h"
#include "cli/help.h"
#include "core/error.h"
#include "core/idle_threads.h"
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
// (on 2 cores). OpenBLAS's workers, in turn, keep polling for 2^28 cycles (about 0.1 s) after
// each matmul; OPENBLAS_THREAD_TIMEOUT=20 (2^20 cycles, well under a millisecond) lets them
// sleep between a training step's matmuls: DeBERTa-v3-xsmall's training step 4% faster and 40%
// less system time (docs/performance.md). `serve` keeps OpenBLAS's polling: there the requests
// come a millisecond or so apart, and with workers woken for each one's matmuls a quickstart
// model answered 8 clients 949 and 850 pairs/s instead of 992 and 1033 (two runs, batching off).
// Both libraries read their variable only once, in their ELF constructors, which run before main
// (and after libc resets the environment, so not even .preinit_array can set it). So a command that
// runs a model re-executes itself once with what is unset set; a value the user chose is kept, and
// a failed exec just continues with the libraries' defaults.
void ensure_idle_threads_sleep(int argc, char** argv) {
  static const std::set<std::string> kModelCommands = {
      "bench",      "train",  "pretrain",   "predict", "eval",
      "experiment", "recipe", "quickstart", "explain", "serve"};
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--threads") {
      ++i;  // its value
      continue;
    }
    if (!arg.empty() && arg[0] == '-') continue;  // -q, --quiet, --threads=N, --help, ...
    if (kModelCommands.count(arg) == 0) return;   // the subcommand
    const bool omp = std::getenv("OMP_WAIT_POLICY") == nullptr;
    const bool blas = std::getenv("OPENBLAS_THREAD_TIMEOUT") == nullptr && arg != "serve";
    if (!omp && !blas) return;
    if (omp) setenv("OMP_WAIT_POLICY", cohex::kOmpWaitPolicy, /*overwrite=*/0);
    if (blas) setenv("OPENBLAS_THREAD_TIMEOUT", cohex::kOpenBlasThreadTimeout, /*overwrite=*/0);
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

namespace {

// Every subcommand, in the order `cohex --help` lists them: its group there and its one line.
struct CommandEntry {
  const char* name;
  void (*add)(CLI::App& app);
  const char* group;
  const char* summary;
};

const CommandEntry kCommands[] = {
    {"split", cohex::cli::add_split_command, "Data",
     "Build the paper's train/val/test pair files from the authors' two datasets"},
    {"data", cohex::cli::add_data_command, "Data",
     "Inspect datasets and split files (stats, compare)"},
    {"datagen", cohex::cli::add_datagen_command, "Data",
     "Generate counterfactual failure explanations with the household simulator"},
    {"rules", cohex::cli::add_rules_command, "Data",
     "Label pairs by the paper's proposition rules, without a model"},
    {"tokenize", cohex::cli::add_tokenize_command, "Data",
     "Print the token ids a model folder's tokenizer gives each pair"},
    {"vocab", cohex::cli::add_vocab_command, "Training",
     "Train a SentencePiece vocabulary on corpus files"},
    {"pretrain", cohex::cli::add_pretrain_command, "Training",
     "Pre-train a DeBERTa-v2/v3 encoder with masked language modelling"},
    {"train", cohex::cli::add_train_command, "Training",
     "Fine-tune a classifier with the paper's recipe"},
    {"export", cohex::cli::add_export_command, "Training",
     "Write a trained model as a Hugging Face folder"},
    {"predict", cohex::cli::add_predict_command, "Evaluation",
     "Classify premise/hypothesis pairs with a model folder"},
    {"eval", cohex::cli::add_eval_command, "Evaluation",
     "Score a model or a predictions file on a split (the paper's Tables I-IV)"},
    {"experiment", cohex::cli::add_experiment_command, "Evaluation",
     "Run split, train and eval for every system of an experiment config"},
    {"recipe", cohex::cli::add_recipe_command, "Evaluation",
     "Run the offline recipe: data, vocabulary, pre-training, fine-tuning, tables"},
    {"quickstart", cohex::cli::add_quickstart_command, "Evaluation",
     "Run the whole pipeline on generated data in minutes; no download needed"},
    {"report", cohex::cli::add_report_command, "Evaluation",
     "Write one self-contained HTML page over experiment or quickstart folders"},
    {"explain", cohex::cli::add_explain_command, "Explanation",
     "Explain a robot failure coherently from one episode (paper Sec. III)"},
    {"serve", cohex::cli::add_serve_command, "Explanation",
     "Serve a model folder over HTTP: classify pairs and explain episodes, batched"},
    {"bench", cohex::cli::add_bench_command, "Tools",
     "Time training steps and inference of an architecture or over split files"},
    {"launch", cohex::cli::add_launch_command, "Tools",
     "Start N ranks of a data-parallel cohex command on this host, as torchrun does"},
    {"config-reference", cohex::cli::add_config_reference_command, "Tools",
     "Print every key of the training and pre-training configs with its default"},
};

// The one lines of subcommands' own subcommands (`cohex data --help`).
const std::pair<const char*, const char*> kNestedSummaries[] = {
    {"data stats", "Count records per label, task type and premise type"},
    {"data compare", "Generator fidelity: which of the reference's sentence forms a dataset has"},
};

}  // namespace

int cohex::cli::run_command_line(int argc, char** argv) {
  ensure_idle_threads_sleep(argc, argv);
  cohex::model::configure_allocator();
  CLI::App app{
      "cohex: coherence assessment of multimodal explanations of robot failures\n"
      "(Pramanick & Rossi, IROS 2024)."};
  // Before the subcommands, which take the formatter of the app they are added to.
  auto formatter = std::make_shared<cohex::cli::HelpFormatter>();
  app.formatter(formatter);
  app.require_subcommand(1);
  // Global flags are accepted after the subcommand too (`cohex predict ... --threads 1 -q`): a
  // subcommand passes the options it does not know to the main app.
  app.fallthrough();
  app.set_help_flag("-h,--help", "print this help and exit");
  app.set_version_flag("--version",
                       std::string("cohex ") + cohex::version() + " (" + cohex::git_commit() + ")",
                       "print the version and exit");
  int threads = 0;
  bool quiet = false;
  app.add_option("--threads", threads, "LibTorch intra-op threads (0 = all cores)")
      ->check(cohex::cli::non_negative_number());
  app.add_flag("-q,--quiet", quiet,
               "no progress bars or status lines on stderr: only errors, warnings and the result");
  app.parse_complete_callback([&] {
    cohex::Progress::set_quiet(quiet);
    cohex::model::set_threads(threads);
  });

  for (const CommandEntry& c : kCommands) {
    c.add(app);
    app.get_subcommand(c.name)->group(c.group);
    formatter->set_summary(c.name, c.summary);
  }
  for (const auto& [path, summary] : kNestedSummaries) formatter->set_summary(path, summary);
  cohex::cli::check_numbers(&app);
  // After the subcommands, which would inherit it.
  app.footer("Run `cohex COMMAND --help` for the options and details of a command.");

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "cohex: error: %s\n", cohex::cli::parse_error_message(app, e).c_str());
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
