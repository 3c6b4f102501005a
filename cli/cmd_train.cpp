// `cohex train`: fine-tune a classifier with the paper's recipe (train/trainer.h).

#include <fmt/format.h>

#include <memory>
#include <string>
#include <vector>

#include "cli/commands.h"
#include "train/options.h"
#include "train/trainer.h"

namespace cohex::cli {

namespace {
struct TrainCommandOptions {
  std::string config;                  // the config file
  std::vector<std::string> overrides;  // --set key=value, in order
  bool resume = false;                 // continue from the newest checkpoint
  bool force = false;                  // take an output_dir holding other files
};
}  // namespace

void add_train_command(CLI::App& app) {
  auto opts = std::make_shared<TrainCommandOptions>();
  auto* sub = app.add_subcommand(
      "train",
      "Fine-tune a classifier (Hugging Face Trainer 4.28 semantics: AdamW, linear schedule, "
      "clipping, label smoothing) and write train_log.jsonl, checkpoint-<step>/, best/, final/, "
      "metrics.json and run_info.json to the config's output_dir");
  sub->add_option("--config", opts->config,
                  "config JSON with model/data/train sections and output_dir (e.g. "
                  "configs/train/paper.json)")
      ->required();
  sub->add_option("--set", opts->overrides,
                  "override one config value, e.g. --set train.epochs=1 (repeatable; the value "
                  "is parsed as JSON when it parses, else taken as a string)");
  sub->add_flag("--resume", opts->resume,
                "continue the run in output_dir from its newest complete checkpoint (same "
                "weights, bit for bit, as an uninterrupted run)");
  add_force_flag(sub, &opts->force, "output_dir");
  sub->callback([opts] {
    train::TrainConfig config = train::load_train_config(opts->config, opts->overrides);
    train::RunOptions run;
    run.resume = opts->resume;
    run.force = opts->force;
    run.command = "cohex train --config " + opts->config;
    for (const auto& o : opts->overrides) run.command += " --set " + o;
    if (opts->resume) run.command += " --resume";
    if (opts->force) run.command += " --force";
    train::TrainResult result = train::run_training(config, run);
    fmt::print("trained {} steps: best val macro-F1 {:.4f} at step {} ({}), final {:.4f} ({})\n",
               result.steps, result.best_val_macro_f1, result.best_step, result.best_dir.string(),
               result.final_val_macro_f1, result.final_dir.string());
  });
}

}  // namespace cohex::cli
