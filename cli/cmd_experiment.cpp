// `cohex experiment CONFIG`: run every system of an experiment (see pipeline/experiment.h).

#include <fmt/format.h>

#include <memory>
#include <sstream>

#include "cli/commands.h"
#include "cli/run_flags.h"
#include "core/error.h"
#include "core/job_pool.h"
#include "pipeline/experiment.h"

namespace cohex::cli {

void add_experiment_command(CLI::App& app) {
  struct Options {
    std::string config;
    std::string models_dir;
    std::string seeds;
    std::string out;
    bool dry_run = false;
    bool report_only = false;
    bool force = false;
    bool allow_seen_unseen = false;
    std::string init;
    int jobs = 1;
    bool retrain = false;
    std::vector<std::string> set;
  };
  auto opts = std::make_shared<Options>();
  auto* sub = app.add_subcommand(
      "experiment",
      "Run split -> train -> eval for every system of an experiment config (e.g. "
      "configs/paper/all.json) whose checkpoint is present; write results.md and results.json");
  sub->add_option("config", opts->config, "experiment config (JSON)")->required();
  sub->add_option("--models-dir", opts->models_dir,
                  "folder holding the downloaded Hugging Face checkpoints (default: the config's, "
                  "usually models/)");
  sub->add_option("--seeds", opts->seeds, "comma-separated training seeds, e.g. 0,1,2");
  sub->add_option("--jobs", opts->jobs,
                  "fine-tune trainings (seeds and systems) run at once, each a `cohex train` "
                  "process with the cores shared out and its progress in <run>/train.log "
                  "(default 1: one after another in this process; the weights are the same "
                  "either way; at most 64)")
      ->check(number_in_range(1, kMaxParallelJobs));
  sub->add_option("--out", opts->out,
                  "output folder (default experiments/<name>): created, or continued when it "
                  "holds a previous run of an experiment (finished runs are reused)");
  add_force_flag(sub, &opts->force);
  sub->add_flag("--dry-run", opts->dry_run, "only list which systems would run or be skipped");
  sub->add_flag("--report-only", opts->report_only,
                "write results.md/json from the runs that have finished (unfinished seeds are "
                "named in the notes); train and generate nothing");
  sub->add_option("--init", opts->init,
                  "start every checkpoint system (zero-shot, and fine-tune without "
                  "\"architecture\") from this model folder instead of its own, e.g. an "
                  "offline-trained model when the hub's is not downloadable; results.md and "
                  "results.json say which rows it replaced");
  sub->add_option("--set", opts->set,
                  "KEY=VALUE applied to every fine-tuned system's training config after its own "
                  "\"set\", e.g. --set train.epochs=1 to shrink a paper config (repeatable; part "
                  "of each run's fingerprint and of results.json's config)");
  sub->add_flag("--retrain", opts->retrain,
                "train again, in place, every run in --out whose fingerprint (settings, data and "
                "init by content) differs from this configuration's; matching runs are still "
                "reused (without it such a run is refused)");
  sub->add_flag("--allow-seen-unseen", opts->allow_seen_unseen,
                "run even when the training data holds one of Table IV's task types "
                "(diagnostics; refused otherwise)");
  sub->callback([opts] {
    pipeline::ExperimentRunOptions ro;
    ro.models_dir = opts->models_dir;
    ro.output_dir = opts->out;
    ro.dry_run = opts->dry_run;
    ro.report_only = opts->report_only;
    ro.force = opts->force;
    ro.config_path = opts->config;
    ro.allow_seen_unseen = opts->allow_seen_unseen;
    ro.init = opts->init;
    ro.jobs = opts->jobs;
    ro.retrain = opts->retrain;
    ro.set = opts->set;
    // The command line as given (flags in a fixed order): run_info.json records it, and an
    // interrupted or refused run advises it to continue.
    const auto arg = [](const std::string& flag, const std::string& value) {
      return value.empty() ? std::string() : " " + flag + " " + shell_word(value);
    };
    ro.command = "cohex experiment " + shell_word(opts->config) +
                 arg("--models-dir", opts->models_dir) + arg("--seeds", opts->seeds) +
                 arg("--out", opts->out) + arg("--init", opts->init);
    for (const std::string& o : opts->set) ro.command += arg("--set", o);
    if (opts->jobs > 1) ro.command += " --jobs " + std::to_string(opts->jobs);
    if (opts->force) ro.command += " --force";
    if (opts->allow_seen_unseen) ro.command += " --allow-seen-unseen";
    if (opts->report_only) ro.command += " --report-only";
    if (opts->retrain) ro.command += " --retrain";
    if (!opts->seeds.empty()) ro.seeds = parse_seeds(opts->seeds);
    auto config = pipeline::load_experiment_config(opts->config);
    const pipeline::ExperimentSummary summary = pipeline::run_experiment(config, ro);
    // Tables I-IV on stdout, as `cohex quickstart` and `cohex recipe` print theirs.
    if (!opts->dry_run) fmt::print("{}", pipeline::results_markdown(summary));
  });
}

}  // namespace cohex::cli
