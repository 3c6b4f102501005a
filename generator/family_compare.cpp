#include "generator/family_compare.h"

#include <filesystem>
#include <map>
#include <set>

#include "core/labels.h"
#include "data/dataset.h"

namespace cohex::generator {

using data::failure_family;
using data::read_triplets_any;

namespace {

// Per family: {count, C, E, N} of the triplet label, then {C, E, N} of the plan pair and of
// the observation pair.
using Counts = std::map<std::string, std::vector<long long>>;

Counts count(const std::vector<Triplet>& ts) {
  Counts out;
  auto column = [](const std::string& label) {
    auto c = parse_coherence(label);
    return c ? static_cast<size_t>(*c) : 0;
  };
  for (const auto& t : ts) {
    auto& row = out[failure_family(t.task_id).value_or("(none)")];
    row.resize(10, 0);
    row[0]++;
    row[1 + column(t.label)]++;
    row[4 + column(t.l_plan_exp)]++;
    row[7 + column(t.l_obs_exp)]++;
  }
  return out;
}

}  // namespace

std::vector<CountTable> family_comparison_tables(const std::vector<Triplet>& mine,
                                                 const std::vector<Triplet>& other,
                                                 const std::string& other_name) {
  Counts a = count(mine), b = count(other);
  std::set<std::string> keys;
  for (const auto& [k, v] : a) keys.insert(k);
  for (const auto& [k, v] : b) keys.insert(k);
  const std::string title = "failure family (ref: " + other_name + ")";
  CountTable labels{"failure_family_vs_ref",
                    title,
                    {"count", "C", "E", "N", "ref count", "ref C", "ref E", "ref N"},
                    {}};
  CountTable pairs{"failure_family_pairs_vs_ref",
                   title,
                   {"plan C", "plan E", "plan N", "obs C", "obs E", "obs N", "ref plan C",
                    "ref plan E", "ref plan N", "ref obs C", "ref obs E", "ref obs N"},
                   {}};
  const std::vector<long long> zero(10, 0);
  for (const auto& k : keys) {
    const auto& x = a.count(k) ? a.at(k) : zero;
    const auto& y = b.count(k) ? b.at(k) : zero;
    labels.rows.push_back({k, {x[0], x[1], x[2], x[3], y[0], y[1], y[2], y[3]}});
    pairs.rows.push_back(
        {k, {x[4], x[5], x[6], x[7], x[8], x[9], y[4], y[5], y[6], y[7], y[8], y[9]}});
  }
  return {labels, pairs};
}

void add_family_comparison(DatasetStats* stats,
                           const std::string& path,
                           const std::string& other_path) {
  auto mine = read_triplets_any(path);
  auto other = read_triplets_any(other_path, "--compare");
  for (auto& t : family_comparison_tables(mine, other,
                                          std::filesystem::path(other_path).filename().string())) {
    stats->tables.push_back(std::move(t));
  }
}

}  // namespace cohex::generator
