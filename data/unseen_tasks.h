#pragma once
// The held-out task types of a split: the `unseen` subset (paper Sec. V, Table IV) is
// a property of the split that was made, so every command that scores a test file asks one
// function which task types it holds out and where that is written.

#include <optional>
#include <string>
#include <vector>

#include "core/pair_record.h"

namespace cohex::data {

/// The task types of a test file's `unseen` subset and where they came from.
struct UnseenTaskTypes {
  std::vector<std::string> types;  // the `unseen` subset (Table IV); empty = none
  std::string source;              // "split7/run_info.json", "--unseen-task-types", "the
                                   // authors' preprocessed files", or why there are none
  bool paper = false;              // the paper's three, so that its Table IV rows compare
};

/// The held-out task types of `test_path`, decided in one place for eval, experiment, train
/// and recipe:
///   1. the folder of a `cohex split` (its run_info.json records "unseen_task_types"): those;
///      an explicit setting that disagrees with them is a UserError naming both;
///   2. otherwise an explicit setting (`explicit_types`, named `setting_name` in messages);
///   3. otherwise the authors' preprocessed files (recognised by SHA-256, wherever they were
///      copied): the paper's three;
///   4. otherwise none (the `unseen` subset is empty and the source says how to set it).
UnseenTaskTypes resolve_unseen_task_types(
    const std::string& test_path,
    const std::optional<std::vector<std::string>>& explicit_types,
    const std::string& setting_name);

/// Whether `path` is one of the authors' preprocessed split files (train/val/test.csv) by its
/// SHA-256 (../shared/coexp/SHA256SUMS).
bool is_authors_split_file(const std::string& path);

/// Refuses (UserError naming `where`) training pairs of a task type in `unseen_task_types`:
/// the `unseen` subset must hold task types that no training data has seen. `hint` ends the
/// message with how to fix it.
void check_unseen_stay_unseen(const std::vector<PairRecord>& train,
                              const std::vector<std::string>& unseen_task_types,
                              const std::string& where,
                              const std::string& hint =
                                  "give the generator config \"exclude_task_types\", or change "
                                  "\"data.unseen_task_types\"");

/// "task types unseen in training (water plant, cook egg)", Table IV's caption for `types`.
std::string unseen_caption(const std::vector<std::string>& types);

}  // namespace cohex::data
