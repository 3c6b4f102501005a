#pragma once
// `cohex data stats FILE --compare OTHER`: the failure-family tables of a generated
// dataset next to those of another dataset, typically the authors' CounterFactual file, so
// that the generator's balance of families, triplet labels and pair labels can be read off
// against the paper's data row by row.

#include <string>
#include <vector>

#include "data/stats.h"
#include "data/triplet.h"

namespace cohex::generator {

using data::CountTable;
using data::DatasetStats;
using data::Triplet;

/// Two tables comparing `mine` with `other` per failure family ("dropped_e", ...; records
/// without one count as "(none)"): family × triplet label {count, C, E, N, ref count, ref C,
/// ref E, ref N}, and family × pair labels {plan C/E/N, obs C/E/N, ref plan C/E/N, ref obs
/// C/E/N}, where "ref" columns count `other`. `other_name` heads the key column.
std::vector<CountTable> family_comparison_tables(const std::vector<Triplet>& mine,
                                                 const std::vector<Triplet>& other,
                                                 const std::string& other_name);

/// Reads both JSON datasets and appends family_comparison_tables() to `stats` (the stats of
/// `path`). UserError when either file is not a valid JSON dataset.
void add_family_comparison(DatasetStats* stats,
                           const std::string& path,
                           const std::string& other_path);

}  // namespace cohex::generator
