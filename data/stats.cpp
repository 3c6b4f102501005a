#include "data/stats.h"

#include <algorithm>
#include <map>

#include "core/error.h"
#include "core/file_kind.h"
#include "core/file_util.h"
#include "core/json_fields.h"
#include "core/labels.h"
#include "data/dataset.h"
#include "data/pairs.h"

namespace cohex::data {

namespace {

// Column index of a label in {count, C, E, N}; labels are validated before counting.
size_t label_column(const std::string& label) {
  auto c = parse_coherence(label);
  return c ? 1 + static_cast<size_t>(*c) : 0;
}

const std::vector<std::string> kLabelColumns = {"count", "C", "E", "N"};

CountTable label_table(const std::vector<std::string>& labels) {
  CountTable t{"label", "label", {"count"}, {}};
  for (Coherence c : {Coherence::kC, Coherence::kE, Coherence::kN}) {
    long long n = std::count(labels.begin(), labels.end(), std::string(to_string(c)));
    t.rows.push_back({to_string(c), {n}});
  }
  return t;
}

// Adds the failure-family table when any task_id carries one.
void add_family_table(const std::vector<std::string>& task_ids,
                      const std::vector<std::string>& labels,
                      DatasetStats* stats) {
  std::vector<std::string> keys, key_labels;
  for (size_t i = 0; i < task_ids.size(); ++i) {
    if (auto family = failure_family(task_ids[i])) {
      keys.push_back(*family);
      key_labels.push_back(labels[i]);
    }
  }
  if (keys.empty()) return;
  stats->tables.push_back(
      count_by_key_and_label("failure_family", "failure family", keys, key_labels));
}

std::string pad_left(const std::string& s, size_t width) {
  return s.size() >= width ? s : std::string(width - s.size(), ' ') + s;
}

std::string pad_right(const std::string& s, size_t width) {
  return s.size() >= width ? s : s + std::string(width - s.size(), ' ');
}

}  // namespace

std::optional<std::string> failure_family(const std::string& task_id) {
  static const std::string kMarker = "autogen_";
  auto at = task_id.find(kMarker);
  if (at == std::string::npos || at + kMarker.size() == task_id.size()) return std::nullopt;
  return task_id.substr(at + kMarker.size());
}

CountTable count_by_key_and_label(const std::string& name,
                                  const std::string& title,
                                  const std::vector<std::string>& keys,
                                  const std::vector<std::string>& labels) {
  std::map<std::string, std::vector<long long>> counts;
  for (size_t i = 0; i < keys.size(); ++i) {
    auto& row = counts.try_emplace(keys[i], kLabelColumns.size(), 0LL).first->second;
    ++row[0];
    if (size_t col = label_column(labels[i])) ++row[col];
  }
  CountTable t{name, title, kLabelColumns, {}};
  for (auto& [key, row] : counts) t.rows.push_back({key, row});
  return t;
}

DatasetStats triplet_stats(const std::vector<Triplet>& triplets, const std::string& source) {
  DatasetStats s{source, "triplets", static_cast<long long>(triplets.size()), {}};
  std::vector<std::string> labels, task_ids, task_types, premise_types, pair_labels, combos;
  std::vector<std::string> annotated;
  for (const auto& t : triplets) {
    labels.push_back(t.label);
    task_ids.push_back(t.task_id);
    task_types.push_back(task_type_of(t.task_id));
    premise_types.insert(premise_types.end(), {"observation", "plan"});
    pair_labels.insert(pair_labels.end(), {t.l_obs_exp, t.l_plan_exp});
    combos.push_back(t.label + " " + t.l_plan_exp + " " + t.l_obs_exp);
    annotated.push_back(t.comment ? "with comment" : "without comment");
  }
  s.tables.push_back(label_table(labels));
  s.tables.push_back(
      count_by_key_and_label("pair_label", "pair (premise type)", premise_types, pair_labels));
  CountTable combo =
      count_by_key_and_label("label_combination", "label L_plan L_obs", combos, labels);
  combo.columns = {"count"};
  for (auto& row : combo.rows) row.second.resize(1);
  s.tables.push_back(std::move(combo));
  s.tables.push_back(count_by_key_and_label("task_type", "task type", task_types, labels));
  s.tables.push_back(count_by_key_and_label("annotation", "annotation", annotated, labels));
  add_family_table(task_ids, labels, &s);
  return s;
}

DatasetStats pair_stats(const std::vector<PairRecord>& pairs, const std::string& source) {
  DatasetStats s{source, "pairs", static_cast<long long>(pairs.size()), {}};
  std::vector<std::string> labels, task_ids, task_types, premise_types;
  for (const auto& p : pairs) {
    labels.push_back(p.label);
    task_ids.push_back(p.task_id);
    task_types.push_back(p.task_type);
    premise_types.push_back(p.premise_type);
  }
  s.tables.push_back(label_table(labels));
  s.tables.push_back(count_by_key_and_label("task_type", "task type", task_types, labels));
  s.tables.push_back(count_by_key_and_label("premise_type", "premise type", premise_types, labels));
  add_family_table(task_ids, labels, &s);
  return s;
}

DatasetStats file_stats(const std::string& path) {
  check_exists(path, "");
  const std::string text = read_file(path);
  // Triplets (either layout) by content, else the pairs of whatever parse_pairs_any reads.
  if (is_triplets_kind(sniff_file_kind(text))) {
    return triplet_stats(parse_triplets_any(text, path), path);
  }
  return pair_stats(parse_pairs_any(text, path, "data stats"), path);
}

std::string format_stats_text(const DatasetStats& stats) {
  std::string out = stats.source + ": " + std::to_string(stats.records) + " " + stats.kind + "\n";
  for (const auto& table : stats.tables) {
    size_t key_width = table.title.size();
    for (const auto& row : table.rows) key_width = std::max(key_width, row.first.size());
    std::vector<size_t> widths;
    for (size_t c = 0; c < table.columns.size(); ++c) {
      size_t w = table.columns[c].size();
      for (const auto& row : table.rows) w = std::max(w, std::to_string(row.second[c]).size());
      widths.push_back(w);
    }
    out += "\n" + pad_right(table.title, key_width);
    for (size_t c = 0; c < table.columns.size(); ++c) {
      out += "  " + pad_left(table.columns[c], widths[c]);
    }
    out += "\n";
    for (const auto& [key, counts] : table.rows) {
      out += pad_right(key, key_width);
      for (size_t c = 0; c < counts.size(); ++c) {
        out += "  " + pad_left(std::to_string(counts[c]), widths[c]);
      }
      out += "\n";
    }
  }
  return out;
}

std::string format_stats_json(const DatasetStats& stats) {
  OrderedJson doc;
  doc["source"] = stats.source;
  doc["kind"] = stats.kind;
  doc["records"] = stats.records;
  OrderedJson tables = OrderedJson::object();
  for (const auto& table : stats.tables) {
    OrderedJson rows = OrderedJson::object();
    for (const auto& [key, counts] : table.rows) {
      if (table.columns.size() == 1) {
        rows[key] = counts[0];
      } else {
        OrderedJson cells = OrderedJson::object();
        for (size_t c = 0; c < counts.size(); ++c) cells[table.columns[c]] = counts[c];
        rows[key] = std::move(cells);
      }
    }
    tables[table.name] = std::move(rows);
  }
  doc["tables"] = std::move(tables);
  return doc.dump(2) + "\n";
}

}  // namespace cohex::data
