#pragma once
// The generator at scale: a config with a "scale" object generates from a deck of
// distinct candidates instead of by rejection. The task variants are expanded from the world
// model (scale_variants.h) and laid out with distractors; every injection of every family that
// a layout admits is one deck entry when its (plan until failure, explanations) differ from
// every other entry's, so that the deck counts the distinct (plan premise, hypothesis) pairs
// each cell can have: entries × phrasings. A request beyond that space is refused before any
// record is made, with the number that fits.
//
// Records are made per partition, one partition per (family, phrasing): two records of
// different partitions have different explanations, so neither of their pairs can be equal and
// duplicates are detected by hashing within a partition only. Each partition draws its cells'
// entries in a seeded random order without replacement (an entry is tried once), its records in
// a seeded random order of tasks and variants, and is written in partition order: memory stays
// flat, partitions run on worker threads, and `--shard K/N` writes the partitions of shard K,
// whose files concatenated in order are the single run's bytes.

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "generator/generator.h"
#include "generator/scale_variants.h"
#include "generator/triplet_stream.h"

namespace cohex::generator {

/// The distinct space of one (task, family, variant) cell.
struct SpaceRow {
  std::string task;         // task name
  std::string cell;         // "<family>_<e|c>"
  long long entries = 0;    // distinct (plan until failure, injection) candidates
  long long phrasings = 0;  // explanation phrasings per entry
  long long capacity = 0;   // entries × phrasings: distinct plan pairs (shared by _e and _c)
  int quota = 0;            // records the config's count asks of the cell
};

/// What a scale config can produce.
struct SpaceEstimate {
  std::vector<SpaceRow> rows;  // task-major, families in table order
  long long variants = 0;      // expanded task variants (before layouts)
  bool scale = true;           // the config has "scale" (else: its library's variants only)
  int max_count = 0;           // the largest count whose quotas fit every cell
};

/// Builds the complete deck of `config` (which must have "scale") and reports its space and
/// the largest count that fits.
SpaceEstimate estimate_space(const GeneratorConfig& config, const std::vector<TaskSpec>& library);

/// How one scale run is split.
struct ScaleRun {
  int shard = 0;    // this run's shard, 0-based
  int shards = 1;   // number of shards
  int workers = 1;  // threads making partitions
  std::string out;  // output file (.jsonl: JSON Lines, else the authors' JSON array)
};

/// Generates the records of `run`'s shard and streams them to run.out. UserError (exit 2) at
/// once when config.count exceeds the distinct space, naming the count that fits.
/// `on_progress` (records written so far, records this shard plans) is called from the
/// calling thread.
GenerationReport generate_at_scale(const GeneratorConfig& config,
                                   const std::vector<TaskSpec>& library,
                                   const ScaleRun& run,
                                   const std::function<void(long long, long long)>& on_progress);

/// estimate_space of a config file; a config without "scale" gets the plain generator's space
/// (plain_space.h: every plan pair its variants, failures and phrasings admit; entries are the
/// distinct injections, capacity the distinct plan pairs), which its refusal counts.
SpaceEstimate config_space(const std::string& config_path);

/// Whether `path` holds a generator config (one JSON object that is no record, eval report or
/// episode: FileKind::kGeneratorConfig) rather than a dataset (a JSON array, JSON Lines, a TSV).
bool is_generator_config_file(const std::string& path);

/// The space table as aligned text (for `cohex data stats CONFIG`).
std::string format_space_text(const SpaceEstimate& estimate, const std::string& source);

/// The same as JSON: {"source", "scale", "variants", "max_count", "rows": [...]}.
std::string format_space_json(const SpaceEstimate& estimate, const std::string& source);

}  // namespace cohex::generator
