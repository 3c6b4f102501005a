#pragma once
// From triplets to premise/hypothesis pairs, exactly as the authors' make_splits.py built them
// (paper Sec. IV-A): each triplet gives an observation pair and a plan pair, both with the
// textual explanation as hypothesis.

#include <cstdint>
#include <string>
#include <vector>

#include "core/pair_record.h"
#include "data/triplet.h"

namespace cohex::data {

/// The task types held out of training (make_splits.py: `test_only_tasks`).
extern const std::vector<std::string> kPaperUnseenTaskTypes;

/// The task type of a task_id: the prefix before the first '-', camel case split into
/// lower-case words ("boilWater-6_x" → "boil water", "switchDevices-2" → "switch devices").
/// Words break before an upper-case letter that follows a lower-case one, and before the last
/// capital of a run followed by a lower-case letter ("makeTVStand" → "make tv stand"), as the
/// authors' `camel_case_split`. Only ASCII letters change case.
std::string task_type_of(const std::string& task_id);

/// The observation premise: "Robot attempts to <action>. Robot sees <o1>, <o2>, ...."
std::string observation_premise(const Triplet& triplet);

/// The plan premise: "To <task type>, robot has this plan - <steps lower-cased, ", "-joined>."
std::string plan_premise(const Triplet& triplet);

/// The 64-bit hash under which the generators count a (premise, hypothesis) pair as seen (the
/// text "premise<TAB>hypothesis"; also a scale deck entry's signature): FNV-1a, finished by a
/// splitmix64 step with the length.
uint64_t pair_key_hash(const std::string& key);

/// The two pairs of a triplet, observation first (labelled L_obs_exp), then plan (L_plan_exp).
std::vector<PairRecord> triplet_pairs(const Triplet& triplet);

/// The pairs of a text, by content (core/file_kind.h), never by name: a datagen triplets file
/// (a JSON array or JSON Lines, e.g. the authors' datasets or a generator output) gives
/// triplet_pairs() of every record in file order; labelled pairs JSON Lines and split TSVs are
/// read as core's parse_pairs_jsonl and parse_pairs_tsv read them. Any other kind (predictions,
/// episodes, an eval report, ...) is a UserError naming the kind found and what `role` (the
/// flag or key, e.g. "--data"; may be empty) expects.
std::vector<PairRecord> parse_pairs_any(const std::string& text,
                                        const std::string& source,
                                        const std::string& role = "");

/// The pairs of a file (parse_pairs_any): the one reader of every command that takes pairs
/// (data stats, rules, eval, train, predict). A missing path is "<role> <path>: no such file".
std::vector<PairRecord> read_pairs_file(const std::string& path, const std::string& role = "");

/// How triplets become the pair pool (the split's input) and the test-only list.
struct PairOptions {
  std::vector<std::string> unseen_task_types = kPaperUnseenTaskTypes;  // RoboFail task types
                                                                       // kept out of the pool
  bool hold_out_unseen_counterfactuals = false;  // also send counterfactual records of unseen
                                                 // task types to test_only (the authors did
                                                 // not: their CF data has none)
};

/// The pairs of the two datasets.
struct PairSets {
  std::vector<PairRecord> pool;       // split into train/val/test
  std::vector<PairRecord> test_only;  // appended to test (unseen task types)
};

/// Builds the pairs as make_splits.py does: RoboFail records only when they carry a comment
/// (the annotated ones), in file order, each giving (observation, plan); those whose task type
/// is unseen go to test_only, the rest to the pool. Then every counterfactual record, in file
/// order, into the pool.
PairSets build_pairs(const std::vector<Triplet>& robofail,
                     const std::vector<Triplet>& counterfactual,
                     const PairOptions& options = {});

}  // namespace cohex::data
