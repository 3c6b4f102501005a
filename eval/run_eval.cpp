#include "eval/run_eval.h"

#include <fmt/format.h>

#include <stdexcept>

#include "core/error.h"
#include "core/file_kind.h"
#include "core/file_util.h"
#include "core/paths.h"
#include "core/run_info.h"
#include "data/pairs.h"
#include "data/unseen_tasks.h"
#include "eval/model_predictions.h"
#include "eval/paper_numbers.h"
#include "eval/predictions_file.h"
#include "eval/svg.h"
#include "rules/rule_checker.h"

namespace cohex::eval {
namespace fs = std::filesystem;

namespace {

// The paper row f1.svg compares against: the row of the same name when our system is one of
// the paper's, else the paper's own system.
const PaperRow* reference_row(const std::string& system_name, std::string* label) {
  const PaperTable* table = paper_table_for("all");
  if (table == nullptr) return nullptr;
  const PaperRow* row = paper_row(*table, system_name);
  if (row == nullptr) row = paper_row(*table, kPaperOursSystem);
  if (row != nullptr) {
    *label = "paper: " + row->system;
    if (row->system == kPaperOursSystem) *label += " (DeBERTa-v3-base-NLI fine-tuned)";
  }
  return row;
}

std::string default_system_name(const EvalCommandOptions& o) {
  fs::path p = o.model_dir.empty() ? fs::path(o.predictions_path) : fs::path(o.model_dir);
  if (!p.has_filename()) p = p.parent_path();  // "runs/model/" → "runs/model"
  std::string name = o.model_dir.empty() ? p.stem().string() : p.filename().string();
  // A file just called predictions.jsonl says nothing; its folder does.
  if (!o.model_dir.empty() || name != "predictions") return name.empty() ? "cohex" : name;
  std::string parent = fs::absolute(p).parent_path().filename().string();
  return parent.empty() ? name : parent;
}

}  // namespace

std::string recorded_training_file(const std::string& model_dir) {
  for (fs::path dir : {fs::path(model_dir), fs::path(model_dir).parent_path()}) {
    const fs::path info = dir / "run_info.json";
    if (dir.empty() || !fs::is_regular_file(info)) continue;
    Json doc;
    try {
      doc = read_json_file(info.string());
    } catch (const UserError&) {
      continue;  // not ours to judge here; the model loader reads what it needs
    }
    static const Json::json_pointer kTrain("/config/data/train");
    if (!doc.contains(kTrain) || !doc.at(kTrain).is_string()) continue;
    const std::string train = doc.at(kTrain).get<std::string>();
    if (fs::is_regular_file(train)) return train;
  }
  return "";
}

void write_eval_outputs(const fs::path& dir,
                        const EvalResult& result,
                        const WriteOptions& options) {
  OutputDirRule rule = options.out_rule;
  if (rule.command.empty()) rule.command = "eval";
  const Metrics& all = result.subset("all");
  // f1.svg compares with the paper only on the paper's test split, as report.md does.
  std::string reference_label, note;
  const PaperRow* reference = nullptr;
  if (options.info.paper_split) {
    reference = reference_row(options.info.system_name, &reference_label);
  } else {
    note = paper_rows_absent_line(
        options.info.test_set.empty() ? options.info.data_source : options.info.test_set, all.n);
  }
  std::string report = report_json(result).dump(2) + "\n";
  std::string markdown = report_markdown(result, options.info);
  std::string confusion =
      confusion_svg(all, "Confusion matrix, all test pairs: " + options.info.system_name);
  std::string f1 = f1_svg(all, options.info.system_name, reference, reference_label,
                          "Per-class F1, all test pairs (Table I)", note);
  write_output_dir(dir, rule, [&](const fs::path& tmp) {
    write_file_atomic(tmp / "report.json", report);
    write_file_atomic(tmp / "report.md", markdown);
    write_file_atomic(tmp / "confusion.svg", confusion);
    write_file_atomic(tmp / "f1.svg", f1);
    if (!options.predictions_jsonl.empty()) {
      write_file_atomic(tmp / "predictions.jsonl", options.predictions_jsonl);
    }
    write_run_info(tmp.string(), options.command, options.config, /*seed=*/0);
  });
}

RulesFirstCounts apply_rules_first(const std::vector<PairRecord>& data,
                                   std::vector<PredictionRow>* rows,
                                   bool free_text) {
  if (rows->size() != data.size()) {
    throw std::invalid_argument("apply_rules_first: data and predictions differ in size");
  }
  rules::RuleCheckOptions check_options;
  check_options.free_text = free_text;
  const rules::RuleCheckRun run = rules::check_pairs(data, check_options);
  RulesFirstCounts counts;
  for (size_t i = 0; i < data.size(); ++i) {
    const rules::RuleCheck& check = run.results[i];
    PredictionRow& row = (*rows)[i];
    PredictionRow::RuleOverride rule;
    rule.read = check.label.has_value();
    rule.reason = check.reason;
    rule.fallback = row.label;
    if (check.label) {
      ++counts.read;
      if (*check.label != row.label) ++counts.changed;
      row.label = *check.label;
    }
    row.rule = rule;
  }
  return counts;
}

namespace {

// The flags' own rules, then the paths: a path that is not there is said first; then an
// unusable --out, before spending minutes on a model run. Returns the --out rule.
OutputDirRule check_eval_options(const EvalCommandOptions& o) {
  if (o.model_dir.empty() == o.predictions_path.empty()) {
    throw UserError("cohex eval: give exactly one of --model DIR and --predictions FILE");
  }
  if (o.batch_size < 1) throw UserError("cohex eval: --batch-size must be at least 1");
  if (o.max_length != 0 && o.max_length < 8) {
    throw UserError("cohex eval: --max-length must be 0 (no truncation) or at least 8");
  }
  if (o.out_dir.empty()) throw UserError("cohex eval: --out is required");
  if (o.rules_free_text && !o.rules_first) {
    throw UserError("cohex eval: --rules-free-text reads free text for --rules-first; give both");
  }
  check_exists(o.data_path, "--data");
  if (!o.model_dir.empty()) check_exists(o.model_dir, "--model", "folder");
  if (!o.predictions_path.empty()) check_exists(o.predictions_path, "--predictions");
  for (const std::string& t : o.train_paths) check_exists(t, "--train");
  OutputDirRule rule;
  rule.command = "eval";
  rule.force = o.force;
  rule.inputs = {o.data_path, o.model_dir, o.predictions_path};
  check_output_dir(o.out_dir, rule);
  return rule;
}

// The training data of the `novel` subset: --train, else the file the model's run_info.json
// records. Each must hold none of Table IV's task types (unless --allow-seen-unseen). Returns
// the files read.
std::vector<std::string> read_training_pairs(const EvalCommandOptions& o,
                                             const data::UnseenTaskTypes& unseen,
                                             EvalOptions* eval_options,
                                             ReportInfo* info) {
  std::vector<std::string> train_paths = o.train_paths;
  if (train_paths.empty() && !o.model_dir.empty()) {
    std::string recorded = recorded_training_file(o.model_dir);
    if (!recorded.empty()) train_paths.push_back(recorded);
  }
  if (train_paths.empty()) return train_paths;
  PairKeys keys;
  for (const std::string& path : train_paths) {
    const std::vector<PairRecord> train = data::read_pairs_file(path, "--train");
    // A held-out task type in the training data makes Table IV a seen-task score.
    if (!o.allow_seen_unseen) {
      data::check_unseen_stay_unseen(
          train, unseen.types, path,
          "Table IV's task types are " + unseen.source +
              "; evaluate with --unseen-task-types naming the split's held-out task types, or "
              "pass --allow-seen-unseen to score them anyway (diagnostics)");
    }
    PairKeys more = pair_keys(train);
    keys.insert(more.begin(), more.end());
  }
  eval_options->training_pairs = std::move(keys);
  info->training_source = fmt::format("{}", fmt::join(train_paths, "`, `"));
  return train_paths;
}

// The predictions to score: the model's (--model) or the file's (--predictions).
std::vector<PredictionRow> prediction_rows(const EvalCommandOptions& o,
                                           const std::vector<PairRecord>& data,
                                           ReportInfo* info) {
  std::vector<PredictionRow> rows;
  if (!o.model_dir.empty()) {
    info->predictions_source = "model " + o.model_dir;
    ModelRunOptions run;
    run.batch_size = o.batch_size;
    run.max_length = o.max_length;
    run.quantize = o.quantize;
    return predict_rows(o.model_dir, data, run);
  }
  info->predictions_source = o.predictions_path;
  for (Coherence c : read_predictions_jsonl(o.predictions_path, data, "--predictions")) {
    PredictionRow row;
    row.label = c;
    rows.push_back(row);
  }
  return rows;
}

// The run's settings as run_info.json records them.
Json eval_run_config(const EvalCommandOptions& o,
                     const ReportInfo& info,
                     const data::UnseenTaskTypes& unseen,
                     const std::vector<std::string>& train_paths,
                     const std::optional<RulesFirstCounts>& rules) {
  Json config = {
      {"data", o.data_path},
      {"model", o.model_dir.empty() ? Json(nullptr) : Json(o.model_dir)},
      {"predictions", o.predictions_path.empty() ? Json(nullptr) : Json(o.predictions_path)},
      {"out", o.out_dir},
      {"batch_size", o.batch_size},
      {"max_length", o.max_length},
      {"name", info.system_name},
      {"unseen_task_types", unseen.types},
      {"unseen_task_types_from", unseen.source},
      {"allow_seen_unseen", o.allow_seen_unseen},
      {"train", train_paths},
      {"rules_first", o.rules_first},
      {"rules_free_text", o.rules_free_text}};
  if (rules) {
    config["rules_first_read"] = rules->read;
    config["rules_first_changed"] = rules->changed;
  }
  return config;
}

}  // namespace

EvalResult run_eval(const EvalCommandOptions& options, const std::string& command) {
  // coexp:REL names a file of the authors' data, as in train and experiment configs.
  EvalCommandOptions o = options;
  o.data_path = resolve_coexp_path(o.data_path, "--data");
  for (std::string& t : o.train_paths) t = resolve_coexp_path(t, "--train");
  WriteOptions w;
  w.out_rule = check_eval_options(o);

  std::vector<PairRecord> data = data::read_pairs_file(o.data_path, "--data");
  // The subsets first (Table IV's task types, the training data of `novel`), so that a wrong
  // setting fails before a model run.
  w.info.system_name = o.system_name.empty() ? default_system_name(o) : o.system_name;
  w.info.data_source = o.data_path;
  w.info.paper_split = is_paper_test_split(o.data_path);
  EvalOptions eval_options = o.eval;
  const data::UnseenTaskTypes unseen =
      data::resolve_unseen_task_types(o.data_path, o.unseen_task_types, "--unseen-task-types");
  eval_options.unseen_task_types = unseen.types;
  w.info.unseen_task_types = unseen.types;
  w.info.unseen_source = unseen.source;
  const std::vector<std::string> train_paths =
      read_training_pairs(o, unseen, &eval_options, &w.info);

  std::vector<PredictionRow> rows = prediction_rows(o, data, &w.info);
  std::optional<RulesFirstCounts> rules;
  if (o.rules_first) {
    rules = apply_rules_first(data, &rows, o.rules_free_text);
    w.info.predictions_source = fmt::format(
        "the rule checker where it reads the pair ({} of {} pairs; {} labels changed), {} "
        "otherwise (--rules-first)",
        rules->read, data.size(), rules->changed, w.info.predictions_source);
  }
  std::vector<Coherence> labels;
  for (const PredictionRow& r : rows) labels.push_back(r.label);
  // A predictions file is not copied unless the rule checker changed what it says.
  if (!o.model_dir.empty() || rules) w.predictions_jsonl = format_predictions_jsonl(data, rows);
  EvalResult result = evaluate(data, labels, eval_options);

  w.command = command;
  w.config = eval_run_config(o, w.info, unseen, train_paths, rules);
  write_eval_outputs(o.out_dir, result, w);
  return result;
}

}  // namespace cohex::eval
