#pragma once
// The paper's train/val/test split, bit-identical to the authors' make_splits.py:
// scikit-learn's `train_test_split(pairs, test_size=0.2, random_state=0, stratify=labels)`,
// then the same with test_size=0.1 on the train part; test = split test + unseen-task pairs.

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "core/pair_record.h"
#include "data/numpy_random.h"
#include "data/pairs.h"

namespace cohex::data {

/// scikit-learn's `_approximate_mode` (sklearn/utils/extmath.py): how many of `n_draws` to
/// take from each class. Each class gets floor(count / total * n_draws) (computed in doubles,
/// in that order); the leftover draws go to the classes with the largest remainders, and among
/// equal remainders to `rng.choice(tied, k, replace=False)`, which consumes draws even when all
/// tied classes are taken. Requires n_draws <= the sum of the counts.
std::vector<int64_t> approximate_mode(const std::vector<int64_t>& class_counts,
                                      int64_t n_draws,
                                      RandomState* rng);

/// Row indices of one split.
struct TrainTestIndices {
  std::vector<size_t> train;  // in scikit-learn's (shuffled) order
  std::vector<size_t> test;   // in scikit-learn's (shuffled) order
};

/// scikit-learn's `_validate_shuffle_split` for a float test_size in (0, 1): n_test =
/// ceil(test_size * n), n_train = n - n_test. Returns {n_train, n_test}; UserError when the
/// size is out of range or a part would be empty.
std::pair<int64_t, int64_t> shuffle_split_sizes(int64_t n_samples, double test_size);

/// The first split of `StratifiedShuffleSplit(train_size=n_train, test_size=n_test)` on labels
/// `y`, drawing from `rng`: classes sorted; n_i = approximate_mode(class counts, n_train), then
/// t_i = approximate_mode(counts - n_i, n_test); for each class in order, its row indices
/// (ascending) are permuted with rng.permutation(count) and the first n_i go to train, the next
/// t_i to test; finally train and test are each permuted. UserError (scikit-learn's checks)
/// when a class has fewer than 2 rows or a part is smaller than the number of classes.
TrainTestIndices stratified_shuffle_split(const std::vector<std::string>& y,
                                          int64_t n_train,
                                          int64_t n_test,
                                          RandomState* rng);

/// `train_test_split(rows, test_size=test_size, random_state=seed, stratify=y)`: the split
/// above with a fresh RandomState(seed) and the sizes of shuffle_split_sizes.
TrainTestIndices stratified_train_test_split(const std::vector<std::string>& y,
                                             double test_size,
                                             uint32_t seed);

/// Settings of the paper split (defaults: make_splits.py).
struct SplitOptions {
  uint32_t seed = 0;       // random_state of both train_test_split calls
  double test_size = 0.2;  // fraction of the pool that goes to test
  double val_size = 0.1;   // fraction of the remaining train part that goes to val
};

/// The three split files.
struct PairSplit {
  std::vector<PairRecord> train;
  std::vector<PairRecord> val;
  std::vector<PairRecord> test;  // split test, then the test-only pairs
};

/// The paper split of `pairs`: (train, test) = split(pool, test_size), (train, val) =
/// split(train, val_size), each stratified by label with its own RandomState(seed);
/// test += test_only.
PairSplit paper_split(const PairSets& pairs, const SplitOptions& options = {});

/// Everything `cohex split` does: read the two datasets, build the pairs, split them and write
/// out_dir/{train,val,test}.csv (each atomically) in the authors' TSV layout.
struct SplitFilesOptions {
  std::string robofail_path;        // RoboFail_generated(_w_SRL).json
  std::string counterfactual_path;  // CounterFactual_generated.json
  std::string out_dir;              // receives train.csv, val.csv, test.csv
  bool force = false;               // replace out_dir even when it is not a previous split
  PairOptions pairs;                // unseen task types
  SplitOptions split;               // seed and sizes
};

/// Runs the split described by `options`, writes the three files and, when `command` is not
/// empty, out_dir/run_info.json (core/run_info.h: `command`, the seed and the resolved
/// settings; callers that record provenance themselves pass none). Returns the split. Nothing
/// is written unless both datasets parse and the split succeeds; out_dir is built beside and
/// renamed into place under the output-folder rule of core/output_dir.h (checked first).
PairSplit write_split_files(const SplitFilesOptions& options, const std::string& command = "");

/// Parses a comma-separated list of task types ("make salad, warm water"): items trimmed,
/// empty items dropped (so "" means none).
std::vector<std::string> parse_task_type_list(const std::string& text);

}  // namespace cohex::data
