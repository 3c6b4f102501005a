// `cohex datagen`: the counterfactual generator (triplets in the authors' dataset format) and,
// with --episodes, whole episodes (plan, observations, explanation) for `cohex explain`.

#include <cstdio>
#include <memory>
#include <string>
#include <tuple>
#include <utility>

#include "cli/commands.h"
#include "core/error.h"
#include "generator/generator.h"

namespace cohex::cli {

namespace {

struct DatagenFlags {
  generator::DatagenOptions options;
  uint64_t seed = 0;
  int count = 0;
  std::string shard;
};

// "K/N" → {K, N}; UserError otherwise.
std::pair<int, int> parse_shard(const std::string& text) {
  size_t slash = text.find('/');
  try {
    if (slash != std::string::npos) {
      size_t a = 0, b = 0;
      int k = std::stoi(text.substr(0, slash), &a);
      int n = std::stoi(text.substr(slash + 1), &b);
      if (a == slash && b == text.size() - slash - 1 && n >= 1 && k >= 0 && k < n) return {k, n};
    }
  } catch (const std::exception&) {
  }
  throw UserError("--shard: expected K/N with 0 <= K < N (e.g. 0/4), got \"" + text + "\"");
}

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
  sub->add_option("--out", flags->options.out,
                  "output file (written atomically): the authors' JSON array, or JSON Lines when "
                  "it ends in .jsonl; every command that reads triplets takes either")
      ->required();
  auto* seed = sub->add_option("--seed", flags->seed, "random seed (overrides the config's)");
  auto* count =
      sub->add_option("--count", flags->count, "number of records (overrides the config's)")
          ->check(positive_number());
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
  sub->add_option("--shard", flags->shard,
                  "with a \"scale\" config: write shard K of N (0-based, e.g. 0/4); the shards' "
                  "files concatenated in order are the single run's bytes");
  sub->add_flag("--allow-fewer", flags->options.allow_fewer,
                "a plain config that cannot make --count distinct records writes what it makes "
                "(with a warning) instead of exiting with status 2");
  sub->add_option("--workers", flags->options.workers,
                  "with a \"scale\" config: threads making records (the output is the same "
                  "for any number)")
      ->check(positive_number());
  sub->callback([flags, seed, count] {
    if (!flags->shard.empty()) {
      std::tie(flags->options.shard, flags->options.shards) = parse_shard(flags->shard);
    }
    if (*seed) flags->options.seed = flags->seed;
    if (*count) flags->options.count = flags->count;
    generator::GenerationReport report = generator::run_datagen(flags->options);
    std::fputs(generator::format_report(report, flags->options.out).c_str(), stderr);
  });
}

}  // namespace cohex::cli
