#pragma once
// The evaluation report: metrics on the subsets the paper's Tables I–IV report on (plus the
// triplet level), as report.json and as report.md with the paper's numbers beside ours.

#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "core/json_fields.h"
#include "core/labels.h"
#include "core/pair_record.h"
#include "eval/metrics.h"

namespace cohex::eval {

/// The paper's subsets, first in every report: `all` (Table I), `plan` (Table II),
/// `observation` (Table III), `unseen` (Table IV) and `triplet` (not in the paper).
extern const std::vector<std::string> kSubsetNames;

/// The leakage-aware and per-source subsets that follow them:
///   `novel`                 test pairs whose (premise, hypothesis) is not a training pair
///                           (only when EvalOptions::training_pairs is set; 91 of the paper's
///                           364 test pairs also occur in its train.csv);
///   `source:robofail`       pairs of RoboFail records (free-text explanations);
///   `source:counterfactual` pairs of counterfactual records (task_id "...-autogen_<family>");
///   `family:<family>`       counterfactual pairs of one failure family and variant, e.g.
///                           `family:dropped_e` (only families present in the data).
extern const char* const kNovelSubset;
extern const char* const kRoboFailSubset;
extern const char* const kCounterfactualSubset;
extern const char* const kFamilySubsetPrefix;  // "family:"

/// (premise, hypothesis) of pairs: what `novel` compares against.
using PairKeys = std::set<std::pair<std::string, std::string>>;

/// The keys of `pairs`.
PairKeys pair_keys(const std::vector<PairRecord>& pairs);

/// Whether a pair comes from a counterfactual record: its task_id holds "autogen", as the
/// authors' CounterFactual file and cohex's generator name them ("boilWater-x-autogen_dropped_e").
bool is_counterfactual_pair(const PairRecord& pair);

/// What the subsets are made of.
struct EvalOptions {
  // Task types held out of training (paper Sec. V, Table IV); pairs whose task_type is one of
  // these form the `unseen` subset.
  std::vector<std::string> unseen_task_types = {"make salad", "warm water", "store egg"};
  // The training pairs; when set, `novel` holds the evaluated pairs not among them.
  std::optional<PairKeys> training_pairs;
};

/// The metrics of one subset.
struct SubsetMetrics {
  std::string name;  // one of kSubsetNames, or novel / source:* / family:*
  Metrics metrics;   // computed over the subset's examples
};

/// The result of one evaluation: every subset of kSubsetNames, in that order, then `novel`
/// (when asked for), `source:robofail`, `source:counterfactual` and the `family:*` subsets by
/// family name (generator::kAllFamilies' order), _e before _c.
struct EvalResult {
  std::vector<SubsetMetrics> subsets;

  /// The metrics of subset `name`; throws std::out_of_range for an unknown name.
  const Metrics& subset(const std::string& name) const;

  /// Whether the result has subset `name`.
  bool has_subset(const std::string& name) const;

  /// The names of the subsets, in report order.
  std::vector<std::string> subset_names() const;

  /// Macro-F1 over all pairs (Table I's last column), what model selection maximises.
  double macro_f1() const { return subset("all").macro_f1; }
};

/// Evaluates `predictions[i]` against `data[i].label` for every subset (see EvalResult).
///
/// `triplet` holds one example per task_id that has both a plan pair and an observation pair in
/// `data`: its gold label is compose() of the gold labels of that task_id's pairs, its predicted
/// label compose() of their predictions (the paper's rule, Sec. III-B). Throws UserError when the
/// sizes differ or a gold label is not E/N/C.
EvalResult evaluate(const std::vector<PairRecord>& data,
                    const std::vector<Coherence>& predictions,
                    const EvalOptions& options = {});

/// report.json's document: {"subsets": {NAME: {"n", "accuracy", "macro_f1", "weighted_f1",
/// "per_class": {"C"|"E"|"N": {"precision", "recall", "f1", "support"}}, "confusion":
/// {"labels": ["C","E","N"], "matrix": [[…]]}}}}, matrix rows gold, columns predicted.
OrderedJson report_json(const EvalResult& result);

/// Reads a report.json document back (e.g. to aggregate runs over seeds): the subsets of
/// kSubsetNames are required, the others are read when present and put in report order.
/// Errors are UserErrors naming `source` and the field.
EvalResult parse_report_json(const Json& doc, const std::string& source);

/// What report.md says about where the numbers come from.
struct ReportInfo {
  std::string system_name = "cohex";  // our row's name; matched against the paper's rows
  std::string data_source;            // the evaluated data file, as given
  std::string predictions_source;     // the model folder or predictions file, as given
  std::string training_source;        // what `novel` is relative to; empty: no such subset
  // Table IV's task types (EvalOptions::unseen_task_types) and where they came from; the
  // paper's Table IV rows are printed only when they are the paper's three.
  std::vector<std::string> unseen_task_types = {"make salad", "warm water", "store egg"};
  std::string unseen_source;  // e.g. "split7/run_info.json"; empty: not said
  // Whether the evaluated data is the paper's test split (eval::is_paper_test_split): the
  // paper's rows are printed only then; otherwise one line says why they are not.
  bool paper_split = false;
  std::string test_set;  // what the evaluated data is, in words; empty: data_source
};

/// What a report says instead of the table of `subset` when it holds no pairs, e.g. "no
/// RoboFail pairs in this test set" for `source:robofail`.
std::string empty_subset_sentence(const std::string& subset);

/// `line` (one of the sentences above) as a paragraph of a markdown report: first letter
/// upper-case, a full stop, a blank line.
std::string markdown_sentence(const std::string& line);

/// report.md: one table per paper table (rows = systems, columns ⊥ / ⊨ / ⊭ / macro-F1) with our
/// row first and, when `info.paper_split`, the paper's published rows below it and a difference
/// row when `system_name` names one of the paper's systems (otherwise one line says why the
/// paper's rows are absent); a subset without pairs is one sentence instead of its table; then the
/// triplet table, the novel / source / family subsets (one table), a summary (n, accuracy, weighted
/// F1) and the confusion matrices.
std::string report_markdown(const EvalResult& result, const ReportInfo& info);

}  // namespace cohex::eval
