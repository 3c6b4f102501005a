#include "data/split.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <functional>
#include <set>
#include <stdexcept>

#include "core/error.h"
#include "core/file_kind.h"
#include "core/output_dir.h"
#include "core/run_info.h"
#include "data/dataset.h"
#include "data/pairs.h"

namespace cohex::data {

std::vector<int64_t> approximate_mode(const std::vector<int64_t>& class_counts,
                                      int64_t n_draws,
                                      RandomState* rng) {
  int64_t total = 0;
  for (int64_t c : class_counts) total += c;
  if (n_draws < 0 || n_draws > total) {
    throw std::invalid_argument("approximate_mode: n_draws out of range");
  }
  const size_t k = class_counts.size();
  if (n_draws == 0) return std::vector<int64_t>(k, 0);
  // continuous = class_counts / class_counts.sum() * n_draws, as float64, in this order: the
  // rounding decides which remainders tie.
  std::vector<double> continuous(k), floored(k);
  double floored_sum = 0;
  for (size_t i = 0; i < k; ++i) {
    continuous[i] = static_cast<double>(class_counts[i]) / static_cast<double>(total) *
                    static_cast<double>(n_draws);
    floored[i] = std::floor(continuous[i]);
    floored_sum += floored[i];
  }
  std::vector<int64_t> out(k);
  for (size_t i = 0; i < k; ++i) out[i] = static_cast<int64_t>(floored[i]);
  int64_t need_to_add = static_cast<int64_t>(static_cast<double>(n_draws) - floored_sum);
  if (need_to_add <= 0) return out;

  std::vector<double> remainder(k);
  for (size_t i = 0; i < k; ++i) remainder[i] = continuous[i] - floored[i];
  // np.sort(np.unique(remainder))[::-1]
  std::vector<double> values = remainder;
  std::sort(values.begin(), values.end(), std::greater<double>());
  values.erase(std::unique(values.begin(), values.end()), values.end());
  for (double value : values) {
    std::vector<size_t> inds;  // np.where(remainder == value): ascending
    for (size_t i = 0; i < k; ++i) {
      if (remainder[i] == value) inds.push_back(i);
    }
    int64_t add_now = std::min<int64_t>(static_cast<int64_t>(inds.size()), need_to_add);
    // rng.choice(inds, size=add_now, replace=False) = inds[permutation(len(inds))[:add_now]]
    for (int64_t pick :
         rng->choice_without_replacement(static_cast<int64_t>(inds.size()), add_now)) {
      out[inds[static_cast<size_t>(pick)]] += 1;
    }
    need_to_add -= add_now;
    if (need_to_add == 0) break;
  }
  return out;
}

std::pair<int64_t, int64_t> shuffle_split_sizes(int64_t n_samples, double test_size) {
  if (!(test_size > 0.0 && test_size < 1.0)) {
    throw UserError("split: test size must be a fraction in (0, 1), got " +
                    std::to_string(test_size));
  }
  const auto n_test = static_cast<int64_t>(std::ceil(test_size * static_cast<double>(n_samples)));
  const int64_t n_train = n_samples - n_test;
  if (n_train <= 0) {
    throw UserError("split: with " + std::to_string(n_samples) + " pairs and test size " +
                    std::to_string(test_size) + " the train part would be empty");
  }
  return {n_train, n_test};
}

TrainTestIndices stratified_shuffle_split(const std::vector<std::string>& y,
                                          int64_t n_train,
                                          int64_t n_test,
                                          RandomState* rng) {
  // classes, y_indices = np.unique(y, return_inverse=True)
  std::vector<std::string> classes = y;
  std::sort(classes.begin(), classes.end());
  classes.erase(std::unique(classes.begin(), classes.end()), classes.end());
  const size_t n_classes = classes.size();
  // class_indices = split(argsort(y_indices, kind="mergesort"), ...): per class, rows ascending.
  std::vector<std::vector<size_t>> class_indices(n_classes);
  for (size_t row = 0; row < y.size(); ++row) {
    size_t c = std::lower_bound(classes.begin(), classes.end(), y[row]) - classes.begin();
    class_indices[c].push_back(row);
  }
  std::vector<int64_t> class_counts(n_classes);
  for (size_t c = 0; c < n_classes; ++c) {
    class_counts[c] = static_cast<int64_t>(class_indices[c].size());
    if (class_counts[c] < 2) {
      throw UserError("split: label \"" + classes[c] +
                      "\" has only 1 pair; stratified splitting needs at least 2 per label");
    }
  }
  if (n_train < static_cast<int64_t>(n_classes) || n_test < static_cast<int64_t>(n_classes)) {
    throw UserError("split: train size " + std::to_string(n_train) + " and test size " +
                    std::to_string(n_test) + " must each be at least the number of labels (" +
                    std::to_string(n_classes) + ")");
  }

  std::vector<int64_t> n_i = approximate_mode(class_counts, n_train, rng);
  std::vector<int64_t> remaining(n_classes);
  for (size_t c = 0; c < n_classes; ++c) remaining[c] = class_counts[c] - n_i[c];
  std::vector<int64_t> t_i = approximate_mode(remaining, n_test, rng);

  TrainTestIndices out;
  for (size_t c = 0; c < n_classes; ++c) {
    std::vector<int64_t> perm = rng->permutation(class_counts[c]);
    for (int64_t j = 0; j < n_i[c] + t_i[c]; ++j) {
      size_t row = class_indices[c][static_cast<size_t>(perm[static_cast<size_t>(j)])];
      (j < n_i[c] ? out.train : out.test).push_back(row);
    }
  }
  rng->shuffle(&out.train);
  rng->shuffle(&out.test);
  return out;
}

TrainTestIndices stratified_train_test_split(const std::vector<std::string>& y,
                                             double test_size,
                                             uint32_t seed) {
  auto [n_train, n_test] = shuffle_split_sizes(static_cast<int64_t>(y.size()), test_size);
  RandomState rng(seed);  // check_random_state(random_state)
  return stratified_shuffle_split(y, n_train, n_test, &rng);
}

namespace {

std::vector<std::string> labels_of(const std::vector<PairRecord>& pairs) {
  std::vector<std::string> labels;
  labels.reserve(pairs.size());
  for (const auto& p : pairs) labels.push_back(p.label);
  return labels;
}

std::vector<PairRecord> take(const std::vector<PairRecord>& pairs,
                             const std::vector<size_t>& rows) {
  std::vector<PairRecord> out;
  out.reserve(rows.size());
  for (size_t r : rows) out.push_back(pairs[r]);
  return out;
}

}  // namespace

PairSplit paper_split(const PairSets& pairs, const SplitOptions& options) {
  TrainTestIndices first =
      stratified_train_test_split(labels_of(pairs.pool), options.test_size, options.seed);
  std::vector<PairRecord> train_all = take(pairs.pool, first.train);
  TrainTestIndices second =
      stratified_train_test_split(labels_of(train_all), options.val_size, options.seed);
  PairSplit split;
  split.train = take(train_all, second.train);
  split.val = take(train_all, second.test);
  split.test = take(pairs.pool, first.test);
  split.test.insert(split.test.end(), pairs.test_only.begin(), pairs.test_only.end());
  return split;
}

namespace {

// Mistakes that would otherwise split without a word: the two files swapped (the
// RoboFail side then has no annotated record and the split holds no RoboFail pair), or a
// held-out task type that no RoboFail record has (a typo holds out nothing).
void check_split_inputs(const std::vector<Triplet>& robofail, const SplitFilesOptions& options) {
  std::set<std::string> types;
  for (const Triplet& t : robofail) {
    if (t.comment) types.insert(task_type_of(t.task_id));
  }
  if (types.empty()) {
    throw UserError("--rf " + options.robofail_path + ": none of its " +
                    std::to_string(robofail.size()) +
                    " records has a \"comment\" (RoboFail's annotated records do, and only those "
                    "are used); are --rf and --cf swapped?");
  }
  for (const std::string& type : options.pairs.unseen_task_types) {
    if (types.count(type)) continue;
    std::string known;
    for (const std::string& k : types) known += (known.empty() ? "" : ", ") + k;
    throw UserError("--unseen-task-types: no annotated RoboFail record of " +
                    options.robofail_path + " has task type \"" + type + "\" (it has: " + known +
                    ")");
  }
}

}  // namespace

PairSplit write_split_files(const SplitFilesOptions& options, const std::string& command) {
  OutputDirRule rule;
  rule.command = "split";
  rule.force = options.force;
  rule.inputs = {options.robofail_path, options.counterfactual_path};
  check_exists(options.robofail_path, "--rf");
  check_exists(options.counterfactual_path, "--cf");
  check_output_dir(options.out_dir, rule);
  std::vector<Triplet> robofail = read_triplets_any(options.robofail_path, "--rf");
  std::vector<Triplet> counterfactual = read_triplets_any(options.counterfactual_path, "--cf");
  check_split_inputs(robofail, options);
  PairSplit split =
      paper_split(build_pairs(robofail, counterfactual, options.pairs), options.split);
  Json config;
  config["robofail"] = options.robofail_path;
  config["counterfactual"] = options.counterfactual_path;
  config["out"] = options.out_dir;
  config["seed"] = options.split.seed;
  config["test_size"] = options.split.test_size;
  config["val_size"] = options.split.val_size;
  config["unseen_task_types"] = options.pairs.unseen_task_types;
  config["hold_out_unseen_counterfactuals"] = options.pairs.hold_out_unseen_counterfactuals;
  config["rows"] = {
      {"train", split.train.size()}, {"val", split.val.size()}, {"test", split.test.size()}};
  write_output_dir(options.out_dir, rule, [&](const std::filesystem::path& tmp) {
    write_pairs_tsv((tmp / "train.csv").string(), split.train);
    write_pairs_tsv((tmp / "val.csv").string(), split.val);
    write_pairs_tsv((tmp / "test.csv").string(), split.test);
    if (!command.empty()) write_run_info(tmp.string(), command, config, options.split.seed);
  });
  return split;
}

std::vector<std::string> parse_task_type_list(const std::string& text) {
  std::vector<std::string> out;
  size_t start = 0;
  while (start <= text.size()) {
    size_t comma = text.find(',', start);
    if (comma == std::string::npos) comma = text.size();
    std::string item = text.substr(start, comma - start);
    const auto first = item.find_first_not_of(" \t");
    if (first != std::string::npos) {
      item = item.substr(first, item.find_last_not_of(" \t") - first + 1);
      out.push_back(item);
    }
    start = comma + 1;
  }
  return out;
}

}  // namespace cohex::data
