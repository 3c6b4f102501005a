#pragma once
// The evaluation report: metrics on the subsets the paper's Tables I–IV report on (plus the
// triplet level), as report.json and as report.md with the paper's numbers beside ours.

#include <string>
#include <vector>

#include "core/json_fields.h"
#include "core/labels.h"
#include "core/pair_record.h"
#include "eval/metrics.h"

namespace cohex::eval {

/// The subsets of every report, in report order: `all` (Table I), `plan` (Table II),
/// `observation` (Table III), `unseen` (Table IV) and `triplet` (not in the paper).
extern const std::vector<std::string> kSubsetNames;

/// What the subsets are made of.
struct EvalOptions {
  // Task types held out of training (paper Sec. V, Table IV); pairs whose task_type is one of
  // these form the `unseen` subset.
  std::vector<std::string> unseen_task_types = {"make salad", "warm water", "store egg"};
};

/// The metrics of one subset.
struct SubsetMetrics {
  std::string name;  // one of kSubsetNames
  Metrics metrics;   // computed over the subset's examples
};

/// The result of one evaluation: every subset of kSubsetNames, in that order.
struct EvalResult {
  std::vector<SubsetMetrics> subsets;

  /// The metrics of subset `name`; throws std::out_of_range for an unknown name.
  const Metrics& subset(const std::string& name) const;

  /// Macro-F1 over all pairs (Table I's last column), what model selection maximises.
  double macro_f1() const { return subset("all").macro_f1; }
};

/// Evaluates `predictions[i]` against `data[i].label` for every subset.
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

/// Reads a report.json document back (e.g. to aggregate runs over seeds). Errors are
/// UserErrors naming `source` and the field.
EvalResult parse_report_json(const Json& doc, const std::string& source);

/// What report.md says about where the numbers come from.
struct ReportInfo {
  std::string system_name = "cohex";  // our row's name; matched against the paper's rows
  std::string data_source;            // the evaluated data file, as given
  std::string predictions_source;     // the model folder or predictions file, as given
};

/// report.md: one table per paper table (rows = systems, columns ⊥ / ⊨ / ⊭ / macro-F1) with our
/// row first and the paper's published rows below it; a difference row when `system_name`
/// names one of the paper's systems; then the triplet table, a summary (n, accuracy, weighted
/// F1) and the confusion matrices.
std::string report_markdown(const EvalResult& result, const ReportInfo& info);

}  // namespace cohex::eval
