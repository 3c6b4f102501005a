#pragma once
// `cohex report DIR...`: one self-contained HTML page over experiment (or
// quickstart) output folders: Tables I–IV and the novel / source / family subsets as mean ± sd
// over seeds with bootstrap CIs (the paper's rows beside them on the paper's test split only),
// learning curves from each run's train_log.jsonl, per-class and per-family F1 bars, confusion
// matrices, an error browser over every test pair of every run, and each run's configuration,
// seed, commit and timing. A single `cohex train` or `cohex pretrain` folder gets its log's
// scalars, smoothed as TensorBoard's scalars page smooths them.
//
// The page is XHTML-style (every tag closed, attributes quoted, entities escaped) so that an
// XML checker validates it, holds no URL that a browser would fetch (inline SVG and CSS, one
// small inline script), and is readable with scripts off: every row is in the HTML inside
// <noscript>; with scripts on, the script builds only the shown page of rows from a JSON data
// block and filters, sorts and pages over it.

#include <array>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "core/json_fields.h"
#include "core/labels.h"
#include "core/pair_record.h"
#include "eval/report.h"
#include "pipeline/modes.h"

namespace cohex::pipeline {

/// One test pair with what the error browser shows about it.
struct ReportPair {
  PairRecord pair;        // as in the test split file
  std::string family;     // failure family ("" for RoboFail pairs)
  std::string source;     // "robofail" or "counterfactual"
  bool in_train = false;  // its (premise, hypothesis) is a pair of the training data
  bool unseen = false;    // its task type is one of Table IV's
};

/// One point of a learning curve.
struct CurvePoint {
  double step = 0.0;   // optimiser step
  double value = 0.0;  // the logged value after it
};

/// One scalar of a training log, as TensorBoard names its tags: "train/<field>" for every
/// numeric field of the per-step lines (loss, lr, grad_norm, examples_per_s, ...) and
/// "val/<metric>" for those of the validation lines.
struct ScalarSeries {
  std::string name;                // e.g. "train/loss", "val/macro_f1"
  std::vector<CurvePoint> points;  // in log order
};

/// One evaluated run (a system at one seed), read back from its folder.
struct ReportRun {
  long long seed = 0;                // training seed (0 for zero-shot and rules runs)
  std::string dir;                   // the run's folder
  eval::EvalResult eval;             // eval/report.json
  std::vector<Coherence> predicted;  // per test pair, from predictions.jsonl
  std::vector<std::optional<std::array<double, kNumCoherence>>> probs;  // C, E, N per pair
  std::vector<CurvePoint> loss;       // training loss per step (train/train_log.jsonl)
  std::vector<CurvePoint> val_f1;     // validation macro-F1 per validation
  std::vector<CurvePoint> lr;         // learning rate per step
  std::vector<ScalarSeries> scalars;  // every scalar of the log, in the order first logged
  Json train_config;                  // train/run_info.json's resolved config (null: no training)
  Json eval_config;                   // eval/run_info.json's resolved config (null when absent)
  std::string started_at;             // when the run started (run_info.json), "" when unknown
  double train_seconds = -1.0;        // run_info.json's started_at to metrics.json; -1 unknown
  double examples_per_s = -1.0;       // mean training throughput from the log; -1 unknown
};

/// One system (a row of the tables): its runs, or why it was skipped.
struct ReportSystem {
  std::string name;                         // row name
  SystemMode mode = SystemMode::kFineTune;  // results.json's mode, or the report's own rows'
                                            // (a quickstart's baseline, a pretrain run)
  std::string hub_id;                       // the checkpoint it starts from
  bool skipped = false;                     // it did not run
  std::string skip_reason;                  // why, and what to download where
  std::vector<std::string> notes;           // results.json's notes
  std::vector<ReportRun> runs;              // in seed order
};

/// What a folder given to the report is.
enum class ReportKind {
  kExperiment,  // an experiment or a quickstart track: systems evaluated on a test split
  kTraining,    // one `cohex train` or `cohex pretrain` run: its log's curves, no test split
};

/// One experiment folder (or one quickstart track, or one training run) as the report reads it.
struct ReportExperiment {
  ReportKind kind = ReportKind::kExperiment;
  std::string name;                            // experiment name (quickstart: "<dir> / <track>")
  std::string description;                     // one line, from results.json
  std::string dir;                             // the folder read
  std::string test_source;                     // the test split file
  std::string test_set;                        // what the test split is, in words for the page
                                               // ("generated data", or the file)
  bool paper_split = false;                    // test_source is the paper's test split
                                               // (eval::is_paper_test_split): only then do the
                                               // paper's rows stand beside ours
  std::string git_commit;                      // of the binary that wrote the results
  std::string cohex_version;                   // likewise
  std::vector<std::string> unseen_task_types;  // Table IV's task types
  std::string unseen_from;                     // where they came from
  int bootstrap_samples = 1000;                // resamples for every CI
  std::vector<ReportPair> test;                // the test pairs, in file order
  std::vector<ReportSystem> systems;           // in the experiment's order
  Json config = Json::object();                // the resolved experiment configuration
};

/// Reads an experiment folder (results.json, runs/<system>/<seed>/{train,eval}), a quickstart
/// folder (quickstart.json, one experiment per track) or the output folder of one `cohex train`
/// or `cohex pretrain` run (train_log.jsonl and run_info.json: a kTraining experiment whose one
/// system's one run holds the log's scalars). UserError naming the file and field when the
/// folder is none of these or a file in it is malformed.
std::vector<ReportExperiment> load_report_folder(const std::filesystem::path& dir);

/// One chart: where it goes on the page and as a standalone file.
struct ReportChart {
  std::string file;     // standalone file name, e.g. "tiny-f1-per-class.svg"
  std::string section;  // "curves", "classes", "families" or "confusion"; a training run's
                        // "training", "validation" or "throughput"
  std::string caption;  // one line under it
  std::string svg;      // a standalone SVG document (<?xml?> prolog, xmlns)
};

/// Every chart of the report, in page order, per experiment. A training run has one chart per
/// scalar, as TensorBoard's scalars page draws it: the raw values as a faint line behind their
/// exponential moving average (ema_smoothed at kDefaultSmoothing), which the page's slider
/// recomputes in the browser.
std::vector<ReportChart> report_charts(const ReportExperiment& experiment, size_t index);

/// TensorBoard's scalar smoothing: an exponential moving average with `weight` in [0, 1) on the
/// previous value, debiased (divided by 1 - weight^k after k points) so that the curve starts at
/// the first value rather than at 0. Weight 0 returns the values unchanged.
std::vector<CurvePoint> ema_smoothed(const std::vector<CurvePoint>& raw, double weight);

/// The smoothing weight the page opens with (TensorBoard's default).
inline constexpr double kDefaultSmoothing = 0.6;

/// One CSV file of numbers.
struct ReportCsv {
  std::string file;     // e.g. "tables.csv"
  std::string content;  // RFC 4180: header line, comma-separated, quoted where needed
};

/// The numbers as CSV: tables.csv (every system × subset × seed: n, per-class F1, macro-F1),
/// summary.csv (mean, sd and CI per system × subset), curves.csv (step, loss, val macro-F1, lr
/// per run; every scalar of a training run's log) and pairs.csv (every test pair of every run:
/// gold, predicted, probabilities).
std::vector<ReportCsv> report_csvs(const std::vector<ReportExperiment>& experiments);

/// The HTML page. `page_size` is how many error-browser rows the script shows at once.
std::string html_report(const std::vector<ReportExperiment>& experiments, long long page_size);

/// What `cohex report` is asked to do.
struct HtmlReportOptions {
  std::vector<std::string> dirs;  // experiment, quickstart or training output folders, in order
  std::string out;                // the HTML file to write (atomically)
  std::string svg_dir;            // also the charts as standalone SVG files here ("" = no)
  std::string csv_dir;            // also the numbers as CSV files here ("" = no)
  long long page_size = 20000;    // error-browser rows shown per page with scripts on
  bool force = false;             // the output-folder rule's --force for svg_dir and csv_dir
  std::string command;            // the command line, for run_info.json of those folders
};

/// Reads every folder, writes the page (and the SVG / CSV folders under the output-folder rule)
/// and returns the number of experiments it holds.
size_t write_html_report(const HtmlReportOptions& options);

/// report.html inside `dir`, an experiment or quickstart folder just written, for `cohex
/// experiment` and `cohex quickstart`. Their results are complete without it, so a page that
/// cannot be built is a warning on stderr naming `command`, not a failed run; a page that
/// cannot be written (a full or failing disk) throws UserError like any other output.
void write_report_beside(const std::filesystem::path& dir, const std::string& command);

/// A file- and anchor-safe form of a name: lower-case letters and digits, runs of anything else
/// as one '-' ("DeBERTa-v3-base" -> "deberta-v3-base"); `empty` when nothing is left. The
/// experiment's run folders are named with it too.
std::string file_slug(const std::string& name, const std::string& empty = "x");

/// Rows per page the script shows by default; an error browser with more rows is paged.
inline constexpr long long kDefaultPageSize = 20000;

}  // namespace cohex::pipeline
