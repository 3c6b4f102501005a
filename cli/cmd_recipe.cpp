// `cohex recipe`: the offline recipe (pipeline/recipe.h) in one command.

#include <fmt/format.h>

#include <memory>
#include <string>

#include "cli/commands.h"
#include "core/job_pool.h"
#include "pipeline/recipe.h"

namespace cohex::cli {

void add_recipe_command(CLI::App& app) {
  struct Flags {
    std::string config;
    pipeline::RecipeRunOptions run;
    std::string seeds;
    bool dry_run = false;
  };
  auto flags = std::make_shared<Flags>();
  auto* sub = app.add_subcommand(
      "recipe",
      "The offline recipe (no downloaded weights): generated data -> vocabulary -> pre-training "
      "-> coherence stage -> the paper's fine-tuning over seeds -> Tables I-IV; every stage is "
      "skipped when its output exists with a matching fingerprint (refused when it differs; "
      "--retrain makes it again) and resumed when it was stopped");
  sub->add_option("config", flags->config, "recipe JSON (e.g. configs/offline/recipe.json)")
      ->required();
  sub->add_option("--init", flags->run.init,
                  "fine-tune and evaluate from this pre-trained model folder only (the stages "
                  "before are not run)");
  sub->add_option("--split-dir", flags->run.split_dir,
                  "another split folder with train.csv, val.csv and test.csv (coexp:REL allowed)");
  sub->add_option("--seeds", flags->seeds, "comma-separated fine-tuning seeds (e.g. 0,1,2)");
  sub->add_option("--out", flags->run.output_dir, "output folder (default: the config's)");
  sub->add_option("--jobs", flags->run.jobs,
                  "fine-tuning seeds trained at once, each a `cohex train` process with the "
                  "cores shared out (default: the recipe's \"jobs\", else 1: one after another "
                  "in this process; the weights are the same either way; at most 64)")
      ->check(number_in_range(1, kMaxParallelJobs));
  sub->add_flag("--dry-run", flags->dry_run,
                "check every input and stage config and list the stages; write nothing");
  sub->add_option("--until", flags->run.until,
                  "stop after this stage (data, vocab, pretrain, coherence): no fine-tuning, and "
                  "the test split is not scored; run again without it to go on");
  sub->add_flag("--retrain", flags->run.retrain,
                "make again, in place, every stage and fine-tuning run in --out whose "
                "fingerprint (settings and inputs by content) differs from this recipe's; "
                "matching ones are still reused (without it such a stage is refused)");
  add_force_flag(sub, &flags->run.force);
  sub->callback([flags] {
    pipeline::RecipeConfig config = pipeline::load_recipe_config(flags->config);
    flags->run.command = "cohex recipe " + flags->config;
    if (!flags->run.init.empty()) flags->run.command += " --init " + flags->run.init;
    if (!flags->run.split_dir.empty()) flags->run.command += " --split-dir " + flags->run.split_dir;
    if (!flags->seeds.empty()) {
      flags->run.command += " --seeds " + flags->seeds;
      flags->run.seeds = parse_seeds(flags->seeds);
    }
    if (!flags->run.output_dir.empty()) flags->run.command += " --out " + flags->run.output_dir;
    if (flags->run.jobs > 1) flags->run.command += " --jobs " + std::to_string(flags->run.jobs);
    if (!flags->run.until.empty()) flags->run.command += " --until " + flags->run.until;
    if (flags->run.force) flags->run.command += " --force";
    if (flags->run.retrain) flags->run.command += " --retrain";
    if (flags->dry_run) {
      fmt::print("{}", pipeline::plan_recipe(config, flags->run));
      return;
    }
    pipeline::ExperimentSummary summary = pipeline::run_recipe(config, flags->run);
    if (flags->run.until.empty()) fmt::print("{}", pipeline::results_markdown(summary));
  });
}

}  // namespace cohex::cli
