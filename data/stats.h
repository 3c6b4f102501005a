#pragma once
// Counts over a dataset (JSON triplets) or a split file (TSV pairs), for `cohex data stats`.

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "core/pair_record.h"
#include "data/triplet.h"

namespace cohex::data {

/// One table of counts: a row per key, a column per counted quantity.
struct CountTable {
  std::string name;                  // JSON key, e.g. "task_type"
  std::string title;                 // heading of the key column in text, e.g. "task type"
  std::vector<std::string> columns;  // e.g. {"count"} or {"count", "C", "E", "N"}
  std::vector<std::pair<std::string, std::vector<long long>>> rows;  // in display order
};

/// What `cohex data stats` reports for one file.
struct DatasetStats {
  std::string source;              // the file
  std::string kind;                // "triplets" (JSON dataset) or "pairs" (split TSV)
  long long records = 0;           // triplets or pairs
  std::vector<CountTable> tables;  // in display order; callers may append their own
};

/// The generator's failure family of a task_id: the part after "autogen_"
/// ("boilWater-h5l-autogen_dropped_e" → "dropped_e"); nullopt for hand-written records.
std::optional<std::string> failure_family(const std::string& task_id);

/// Counts `keys` (one per record) with per-label columns: row key → {count, C, E, N} where the
/// label columns count `labels` (parallel to keys). Rows sorted by key.
CountTable count_by_key_and_label(const std::string& name,
                                  const std::string& title,
                                  const std::vector<std::string>& keys,
                                  const std::vector<std::string>& labels);

/// Tables for a triplet dataset: label; pair labels by premise type (each record's L_obs_exp
/// and L_plan_exp); the (label, L_plan_exp, L_obs_exp) combinations; task type × label;
/// annotated (with comment) or not; and failure family × label when any record has one.
DatasetStats triplet_stats(const std::vector<Triplet>& triplets, const std::string& source);

/// Tables for a split file: label, task type × label, premise type × label, and failure
/// family × label when any pair's task_id has one.
DatasetStats pair_stats(const std::vector<PairRecord>& pairs, const std::string& source);

/// Reads `path` by content (core/file_kind.h): triplets in either layout (a JSON array or
/// `cohex datagen` JSON Lines) give triplet_stats, anything pairs::parse_pairs_any reads gives
/// pair_stats. UserError on bad input or a file of another kind.
DatasetStats file_stats(const std::string& path);

/// Aligned plain-text tables, one blank line apart, headed by "<source>: <n> <kind>".
std::string format_stats_text(const DatasetStats& stats);

/// {"source", "kind", "records", "tables": {name: {row: count | {column: count}}}}, indented.
std::string format_stats_json(const DatasetStats& stats);

}  // namespace cohex::data
