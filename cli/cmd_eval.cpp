// `cohex eval`: score a model or a predictions file on a split TSV (paper Tables I–IV).

#include <fmt/format.h>

#include <memory>

#include "cli/commands.h"
#include "core/file_util.h"
#include "eval/run_eval.h"

namespace cohex::cli {

void add_eval_command(CLI::App& app) {
  auto opts = std::make_shared<eval::EvalCommandOptions>();
  auto unseen_types = std::make_shared<std::vector<std::string>>();
  auto* sub = app.add_subcommand(
      "eval",
      "Evaluate a model (--model) or a predictions file (--predictions) on a split TSV and "
      "write report.json, report.md (the paper's Tables I-IV with its published numbers), "
      "confusion.svg, f1.svg and run_info.json to --out");
  sub->add_option(
         "--data", opts->data_path,
         "pairs to evaluate on, by content: a split TSV (e.g. coexp:preprocessed/test.csv, "
         "the authors' file), pairs JSON Lines or a datagen triplets file")
      ->required();
  auto* model = sub->add_option("--model", opts->model_dir,
                                "Hugging Face model folder to run (its own head, labels mapped "
                                "to E/N/C by name; also writes predictions.jsonl)");
  auto* predictions =
      sub->add_option("--predictions", opts->predictions_path,
                      "predictions JSONL: one {\"label\": \"E|N|C\"} per data row, in order, "
                      "optionally with task_id and premise_type, which must match the row");
  model->excludes(predictions);
  predictions->excludes(model);
  sub->add_option("--out", opts->out_dir,
                  "report folder: created, or replaced when it holds a previous eval output")
      ->required();
  add_force_flag(sub, &opts->force);
  sub->add_option("--batch-size", opts->batch_size, "pairs per forward pass (with --model)")
      ->capture_default_str()
      ->check(positive_number());
  sub->add_option("--max-length", opts->max_length,
                  "truncation length in tokens, special tokens included (with --model); 0 = no "
                  "truncation, as predict, tokenize and explain")
      ->capture_default_str()
      ->check(non_negative_number());
  add_quantize_option(sub, &opts->quantize)->needs(model);
  sub->add_option("--name", opts->system_name,
                  "system name of our row in report.md (a paper system name, e.g. Ours or BERT, "
                  "adds a difference row); default: the model folder's or file's name");
  auto* unseen = sub->add_option(
      "--unseen-task-types", *unseen_types,
      "comma-separated task types of the `unseen` subset (Table IV); default: those the split "
      "folder's run_info.json records (`cohex split --unseen-task-types`), the paper's make salad, "
      "warm water, store egg for the authors' files, else none");
  unseen->delimiter(',');
  sub->add_flag("--allow-seen-unseen", opts->allow_seen_unseen,
                "score Table IV even when the training data (--train, or the model's recorded "
                "training file) holds one of its task types (diagnostics; refused otherwise)");
  sub->add_option("--train", opts->train_paths,
                  "training data (split TSV or JSON dataset; repeatable) for the `novel` subset: "
                  "test pairs whose premise and hypothesis are not those of a training pair; "
                  "default: the training file recorded in the model's run_info.json");
  sub->add_flag("--rules-first", opts->rules_first,
                "a hybrid system: the rule checker (`cohex rules`) labels every pair whose text "
                "it reads, the model or predictions file the rest; predictions.jsonl records "
                "rule_read, rule_reason and fallback_label per pair");
  sub->add_flag("--rules-free-text", opts->rules_free_text,
                "with --rules-first: the rule checker also reads free-text explanations that "
                "match no template (`cohex rules --free-text`)");
  sub->callback([opts, unseen, unseen_types] {
    std::string command = "cohex eval --data " + opts->data_path;
    if (!opts->model_dir.empty()) command += " --model " + opts->model_dir;
    if (!opts->predictions_path.empty()) command += " --predictions " + opts->predictions_path;
    command += " --out " + opts->out_dir + " --batch-size " + std::to_string(opts->batch_size) +
               " --max-length " + std::to_string(opts->max_length);
    if (!opts->system_name.empty()) command += " --name " + opts->system_name;
    if (unseen->count() > 0) {
      opts->unseen_task_types = *unseen_types;
      command += fmt::format(" --unseen-task-types '{}'", fmt::join(*unseen_types, ","));
    }
    if (opts->allow_seen_unseen) command += " --allow-seen-unseen";
    for (const std::string& t : opts->train_paths) command += " --train " + t;
    eval::EvalResult result = eval::run_eval(*opts, command);
    for (const eval::SubsetMetrics& s : result.subsets) {
      // An empty subset has no score (0.000 would read as a model that got everything wrong).
      if (s.metrics.n == 0) {
        fmt::print("{:<22} n =    0  (no pairs of this subset in the data)\n", s.name);
        continue;
      }
      fmt::print("{:<22} n = {:>4}  accuracy {:.3f}  macro-F1 {:.3f}\n", s.name, s.metrics.n,
                 s.metrics.accuracy, s.metrics.macro_f1);
    }
    fmt::print("wrote {}\n", display_path(opts->out_dir, "report.md"));
  });
}

}  // namespace cohex::cli
