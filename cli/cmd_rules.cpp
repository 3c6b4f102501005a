// `cohex rules`: the rule checker (the paper's labelling rules) over a split TSV or a triplet
// dataset.

#include <cstdio>
#include <memory>

#include "cli/commands.h"
#include "rules/rule_checker.h"

namespace cohex::cli {

void add_rules_command(CLI::App& app) {
  auto options = std::make_shared<rules::RulesOptions>();
  auto* sub = app.add_subcommand(
      "rules",
      "Label premise/hypothesis pairs from their text by the paper's proposition rules: the "
      "premise (plan or observation) and the explanation are read back into propositions and "
      "judged C if one contradicts, E if one entails, N otherwise; text that matches no known "
      "template is reported unread (label N, \"rule_read\": false), never guessed");
  sub->add_option("--data", options->data,
                  "pairs to label, by content: a split TSV (e.g. preprocessed/test.csv), pairs "
                  "JSON Lines, or a triplets file (a JSON array such as "
                  "CounterFactual_generated.json, or `cohex datagen` JSON Lines), two pairs per "
                  "triplet")
      ->required()
      ->check(CLI::ExistingFile);
  sub->add_option("--out", options->out,
                  "predictions JSON Lines, one {task_id, premise_type, label, rule_read, "
                  "rule_reason} per pair (written atomically)")
      ->required();
  sub->add_option("--report", options->report,
                  "report JSON: read % and agreement % with the file's labels per family, and "
                  "every unread or disagreeing pair with its reason");
  sub->add_flag("--free-text", options->check.free_text,
                "also read explanations that match no template by free-text cues (\"picked up "
                "the book instead of the pan\", \"never opened the fridge\", \"the mug was "
                "dirty\", \"toggled on the toaster before ...\"); the form read is "
                "\"free text: <cues>\" in the report");
  sub->callback([options] {
    rules::RuleCheckRun run = rules::run_rules(*options);
    std::fputs(rules::format_rule_summary(run.summary, options->data).c_str(), stderr);
  });
}

}  // namespace cohex::cli
