#pragma once
// The library side of `cohex eval`: evaluate a model or a predictions file on a split TSV and
// write the report folder. The trainer and the experiment runner call these too.

#include <filesystem>
#include <optional>
#include <string>

#include "core/json_fields.h"
#include "core/output_dir.h"
#include "eval/predictions_file.h"
#include "eval/report.h"
#include "model/quantize.h"

namespace cohex::eval {

/// What write_eval_outputs puts beside the numbers.
struct WriteOptions {
  ReportInfo info;                // names and sources shown in report.md and the charts
  std::string command;            // the command line, recorded in run_info.json
  Json config = Json::object();   // the resolved settings, recorded in run_info.json
  std::string predictions_jsonl;  // predictions.jsonl's content; empty = no such file
  OutputDirRule out_rule;         // who may replace `dir` (command "eval"; force, inputs)
};

/// Writes the report folder `dir` atomically (write_dir_atomic): report.json, report.md,
/// confusion.svg and f1.svg (both for the `all` subset, f1.svg beside the paper's Table I
/// "Ours" row), predictions.jsonl when given, and run_info.json.
///
/// To protect model folders and data from a mistyped --out, `dir` follows the output-folder rule
/// of core/output_dir.h (options.out_rule): an existing `dir` is replaced only when it is empty
/// or a previous eval output, or with force; anything else is a UserError.
void write_eval_outputs(const std::filesystem::path& dir,
                        const EvalResult& result,
                        const WriteOptions& options);

/// Options of `cohex eval`. Exactly one of model_dir and predictions_path is set.
struct EvalCommandOptions {
  std::string data_path;         // split TSV (task_id, task_type, premise_type, ..., label)
  std::string model_dir;         // Hugging Face model folder to run, or empty
  std::string predictions_path;  // predictions JSONL to score, or empty
  std::string out_dir;           // report folder to write
  int batch_size = 32;           // pairs per forward pass (model runs only)
  int max_length = 512;          // truncation length in tokens, specials included (model runs)
  model::Quantize quantize = model::Quantize::kNone;  // the model's Linear layers (model runs)
  std::string system_name;  // our row's name; empty = the model folder's or file's name
  EvalOptions eval;         // subset definitions (unseen_task_types: resolved, below)
  // --unseen-task-types; unset: the split folder's run_info.json or the paper's three for the
  // authors' files (data::resolve_unseen_task_types decides; an explicit list that
  // disagrees with the split folder's is an error).
  std::optional<std::vector<std::string>> unseen_task_types;
  // --allow-seen-unseen: score Table IV even when a training file holds one of its task types
  // (diagnostics; refused otherwise).
  bool allow_seen_unseen = false;
  // Training data for the `novel` subset: split TSVs or JSON datasets, their pairs united;
  // empty: the training file recorded in the model's run_info.json (--model), if any.
  std::vector<std::string> train_paths;
  bool force = false;  // replace out_dir even when it is not a previous eval output
  // --rules-first: a hybrid system. The rule checker (rules/rule_checker.h) labels every pair
  // whose text it reads (the authors' and cohex's templates); the model or predictions file
  // labels the rest (free text, e.g. RoboFail's LLM explanations). Recorded per pair in
  // predictions.jsonl and in run_info.json.
  bool rules_first = false;
  // --rules-free-text: with --rules-first, the rule checker also reads explanations that no
  // template matches by the free-text cues of rules/free_text_reader.h.
  bool rules_free_text = false;
};

/// What --rules-first changed.
struct RulesFirstCounts {
  int read = 0;     // pairs the rule checker read, so labelled by it
  int changed = 0;  // of those, pairs whose rule label differs from the model's or file's
};

/// Replaces the label of every pair the rule checker reads by the rule label (rows[i] predicts
/// data[i]) and records the override in each row; returns the counts.
RulesFirstCounts apply_rules_first(const std::vector<PairRecord>& data,
                                   std::vector<PredictionRow>* rows,
                                   bool free_text = false);

/// The training file a model folder's run records: data.train of the run_info.json of `model_dir`
/// or of its parent (a run's best/ or checkpoint-<step>/), when that file still exists; empty
/// otherwise.
std::string recorded_training_file(const std::string& model_dir);

/// Runs `cohex eval`: reads the data, gets predictions (by running the model through
/// model/predict.h, whose labels are mapped to E/N/C by name, or from the predictions file),
/// evaluates and writes the report folder. `command` is recorded in run_info.json. Returns the
/// result. Bad input is a UserError.
EvalResult run_eval(const EvalCommandOptions& options, const std::string& command);

}  // namespace cohex::eval
