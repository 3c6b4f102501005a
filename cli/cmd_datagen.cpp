// `cohex datagen`: the counterfactual generator (issue 6) and its episodes (issue 9).

#include <cstdio>
#include <memory>

#include "cli/commands.h"
#include "datagen/generator.h"

namespace cohex::cli {

namespace {

struct DatagenFlags {
  datagen::DatagenOptions options;
  uint64_t seed = 0;
  int count = 0;
};

}  // namespace

void add_datagen_command(CLI::App& app) {
  auto flags = std::make_shared<DatagenFlags>();
  auto* sub = app.add_subcommand(
      "datagen",
      "Generate counterfactual failure explanations with the symbolic household simulator "
      "(task library in configs/tasks/), labelled by the paper's proposition rules");
  sub->add_option("--config", flags->options.config,
                  "generator config, e.g. configs/datagen/paper-cf.json")
      ->required()
      ->check(CLI::ExistingFile);
  sub->add_option("--out", flags->options.out, "output JSON file (written atomically)")->required();
  auto* seed = sub->add_option("--seed", flags->seed, "random seed (overrides the config's)");
  auto* count =
      sub->add_option("--count", flags->count, "number of records (overrides the config's)")
          ->check(CLI::PositiveNumber);
  sub->add_option("--seed-episodes", flags->options.seed_episodes,
                  "RoboFail JSON (e.g. RoboFail_generated.json) to sample plans and observation "
                  "sentences from")
      ->check(CLI::ExistingFile);
  sub->add_option("--exclude-task-types", flags->options.exclude_task_types,
                  "comma-separated task names or types never to draw (added to the config's "
                  "exclude_task_types), e.g. 'make salad,warm water,store egg' to keep the "
                  "paper's unseen task types (Table IV) out of training data")
      ->delimiter(',');
  sub->add_flag("--episodes", flags->options.episodes,
                "write full episodes (plan, failure step, scene graph per step, explanation) "
                "instead of triplets");
  sub->callback([flags, seed, count] {
    if (*seed) flags->options.seed = flags->seed;
    if (*count) flags->options.count = flags->count;
    datagen::GenerationReport report = datagen::run_datagen(flags->options);
    std::fputs(datagen::format_report(report, flags->options.out).c_str(), stderr);
  });
}

}  // namespace cohex::cli
