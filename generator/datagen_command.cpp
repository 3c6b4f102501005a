// `cohex datagen` as a function (run_datagen): options, the plain or the "scale" generator,
// the refusal of a count beyond the config's distinct space, the output file, the report.

#include <fmt/format.h>

#include <optional>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/file_util.h"
#include "core/progress.h"
#include "data/dataset.h"
#include "generator/generator.h"
#include "generator/plain_space.h"
#include "generator/scale.h"
#include "generator/triplet_stream.h"

namespace cohex::generator {

using data::read_triplets_any;
using data::write_triplets_json;
using data::write_triplets_jsonl;
namespace {

// Where more than a plain config makes comes from (ends both refusals).
constexpr const char* kScaleHint =
    "use a config with \"scale\" for more (e.g. configs/datagen/paper-cf-scale.json: 10^5)";

// The config with the command line's overrides (--seed, --count, --exclude-task-types).
GeneratorConfig config_with_overrides(const DatagenOptions& options) {
  GeneratorConfig config = read_generator_config(options.config);
  if (options.seed) config.seed = *options.seed;
  if (options.count) {
    if (*options.count < 1) throw UserError("--count must be >= 1");
    config.count = *options.count;
  }
  config.exclude_task_types.insert(config.exclude_task_types.end(),
                                   options.exclude_task_types.begin(),
                                   options.exclude_task_types.end());
  return config;
}

// A "scale" config's run: streamed to options.out, its progress counted in records.
GenerationReport run_at_scale(const GeneratorConfig& config,
                              const std::vector<TaskSpec>& library,
                              const DatagenOptions& options) {
  if (options.episodes) throw UserError("--episodes is not available with a \"scale\" config");
  if (!options.seed_episodes.empty()) {
    throw UserError("--seed-episodes is not available with a \"scale\" config");
  }
  ScaleRun run;
  run.shard = options.shard;
  run.shards = options.shards;
  run.workers = options.workers;
  run.out = options.out;
  std::optional<Progress> progress;
  GenerationReport report =
      generate_at_scale(config, library, run, [&](long long done, long long planned) {
        if (!progress) progress.emplace("datagen", planned);
        progress->update(done);
        if (options.poll) options.poll();
      });
  if (progress) progress->finish();
  return report;
}

// A count beyond every plan pair the config has is refused before any draw (the draws would
// end only after a long run of duplicates). Returns the plain space's largest count.
int check_plain_space(const GeneratorConfig& config,
                      const std::vector<TaskSpec>& library,
                      const DatagenOptions& options) {
  const PlainSpace space = plain_space(config, library);
  const std::string shortfall = plain_shortfall(space, config.count);
  if (!shortfall.empty()) {
    throw UserError(fmt::format(
        "{}: cannot make {} distinct triplets with its family balance ({}); at most {} fit: "
        "ask for at most that (cohex data stats {} shows the space per task and family), or "
        "{}",
        options.config, config.count, shortfall, space.max_count, options.config, kScaleHint));
  }
  return space.max_count;
}

// A plain run that made fewer records than asked is refused, with the count that fits, instead
// of writing a file with fewer records. Within the enumerated space (`space_max`) this is the
// draws giving up (max_attempts, or a long run of duplicates), not the space: both are named.
[[noreturn]] void refuse_short_run(const GenerationReport& report,
                                   std::optional<int> space_max,
                                   const DatagenOptions& options) {
  const std::string within = space_max
                                 ? fmt::format(
                                       ", although its space holds {} (its draws gave up first: "
                                       "max_attempts tries per record, or 250 000 fruitless draws)",
                                       *space_max)
                                 : "";
  throw UserError(fmt::format(
      "{}: cannot make {} distinct triplets with its family balance (the plain generator ran "
      "out of new (premise, hypothesis) pairs: {} made{}); at most {} fit what it made: ask "
      "for at most that, pass --allow-fewer to write what it made, or {}",
      options.config, report.requested, report.space_note, within, report.space_estimate,
      kScaleHint));
}

// Full episodes (--episodes), or the triplets as JSON Lines or the authors' JSON array.
void write_records(const std::vector<GeneratedRecord>& records,
                   const GeneratorConfig& config,
                   const DatagenOptions& options) {
  if (options.episodes) {
    Json all = Json::array();
    for (const auto& r : records) all.push_back(episode_json(r, config.continue_after_failure));
    write_file_atomic(options.out, all.dump(1) + "\n");
  } else if (triplet_format_for(options.out) == TripletFormat::kJsonLines) {
    write_triplets_jsonl(options.out, triplets_of(records));  // as a "scale" config writes it
  } else {
    write_triplets_json(options.out, triplets_of(records));
  }
}

}  // namespace

GenerationReport run_datagen(const DatagenOptions& options) {
  GeneratorConfig config = config_with_overrides(options);
  std::vector<TaskSpec> library = read_generator_library(config);
  if (config.scale) return run_at_scale(config, library, options);
  if (options.shards != 1 || options.workers != 1) {
    throw UserError(options.config +
                    ": --shard and --workers need a config with a \"scale\" object (e.g. "
                    "configs/datagen/paper-cf-scale.json)");
  }
  std::optional<SeedPool> seeds;
  if (!options.seed_episodes.empty()) {
    seeds = build_seed_pool(read_triplets_any(options.seed_episodes, "--seed-episodes"));
    if (seeds->plans.empty() && seeds->sentences.empty()) {
      throw UserError(options.seed_episodes +
                      ": no plan step or observation sentence could be "
                      "parsed");
    }
  }
  config.allow_fewer = options.allow_fewer;
  std::optional<int> space_max;  // the plain space's largest count, when it was enumerated
  // Seed plans are not enumerated.
  if (!seeds && !options.allow_fewer) space_max = check_plain_space(config, library, options);
  GenerationReport report;
  Progress progress("datagen", config.count);
  auto records = generate(config, library, seeds ? &*seeds : nullptr, &report, [&](int done) {
    progress.update(done);
    if (options.poll) options.poll();
  });
  progress.finish();
  if (report.generated < report.requested && !options.allow_fewer) {
    refuse_short_run(report, space_max, options);
  }
  write_records(records, config, options);
  return report;
}

std::string format_report(const GenerationReport& r, const std::string& out) {
  std::string s = "datagen: wrote " + std::to_string(r.generated) + " of " +
                  std::to_string(r.requested) + " records to " + out + "\n";
  // The rejection counts are detail (status), silenced by --quiet; the result line and the
  // warnings are not (they say that the output is short or suspect).
  if (!Progress::quiet()) {
    for (const auto& [why, n] : r.rejected) {
      s += "datagen: rejected " + std::to_string(n) + " candidate(s): " + why + "\n";
    }
  }
  for (const auto& w : r.warnings) s += "datagen: warning: " + w + "\n";
  return s;
}

}  // namespace cohex::generator
