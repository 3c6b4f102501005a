// `cohex explain`: a coherent multimodal explanation of one episode's failure (issue 9).

#include <cstdio>
#include <memory>

#include "cli/commands.h"
#include "explain/run_explain.h"

namespace cohex::cli {

void add_explain_command(CLI::App& app) {
  auto opts = std::make_shared<explain::ExplainOptions>();
  auto* sub = app.add_subcommand(
      "explain",
      "Explain a robot failure coherently (paper Sec. III): classify the episode's textual "
      "explanation against the plan until the failure and the scene sub-graph at the failure "
      "step, compose, and refine (search other key frames when unsupported, replace the text "
      "by the paper's template when contradicted). Writes explanation.json, explanation.svg "
      "and explanation.html into --out");
  sub->add_option("--episode", opts->episode,
                  "episode JSON: one episode or an array (cohex datagen --episodes)")
      ->required()
      ->check(CLI::ExistingFile);
  sub->add_option("--index", opts->index, "which episode of the file (0-based)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  sub->add_option("--model", opts->model,
                  "Hugging Face model folder whose labels are NLI names "
                  "(entailment/neutral/contradiction), e.g. a trained cohex model")
      ->required();
  sub->add_option("--out", opts->out,
                  "output folder: created, or replaced when it holds a previous explain output")
      ->required();
  add_force_flag(sub, &opts->force);
  sub->add_option("--max-length", opts->max_length,
                  "truncate each pair (longest_first) to this many tokens, special tokens "
                  "included; 0 = no truncation")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  sub->callback([opts] {
    explain::ExplainSummary s = explain::run_explain(*opts);
    if (s.found) {
      std::fprintf(stderr, "explain: ⊨ %s\n", s.preview.c_str());
    } else {
      std::fprintf(stderr, "explain: no coherent explanation found (%s): %s\n", s.verdict.c_str(),
                   s.reason.c_str());
    }
    std::fprintf(stderr, "explain: %d classifications; wrote %s/explanation.{json,svg,html}\n",
                 s.classifications, opts->out.c_str());
  });
}

}  // namespace cohex::cli
