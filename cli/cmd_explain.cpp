// `cohex explain`: a coherent multimodal explanation of one episode's failure (paper Sec. III).

#include <cstdio>
#include <memory>

#include "cli/commands.h"
#include "core/file_util.h"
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
      ->check(non_negative_number());
  sub->add_flag("--all", opts->all,
                "explain every episode of the file: --out/episode-K/ for each, and summary.json "
                "and summary.html counting the outcomes (as given, after search, by template, "
                "uncertain, fallback)");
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
      ->check(non_negative_number());
  add_quantize_option(sub, &opts->quantize);
  sub->add_flag("--rules-first", opts->rules_first,
                "the rule checker labels every (premise, text) pair whose text it reads (the "
                "paper's rules over the authors' and cohex's templates), the model the rest, as "
                "cohex eval --rules-first; each classification records which labelled it");
  sub->add_flag("--free-text", opts->rules_free_text,
                "with --rules-first: the rule checker also reads explanations no template "
                "matches, by its free-text cues (as cohex eval --rules-free-text)");
  sub->add_flag(
      "!--every-step", opts->refine.key_frames_only,
      "search every executed step, not only the key frames (steps whose scene graph changed)");
  sub->add_flag("!--no-single-part", opts->refine.fallback_single,
                "do not accept a step where one graphic part alone (plan or scene sub-graph) "
                "supports the text when no step's whole graphic does");
  sub->add_flag("!--before-failure-only", opts->refine.search_after_failure,
                "search only the steps before the failure, even when the episode went on after "
                "it (cohex datagen with \"continue_after_failure\")");
  sub->add_option("--attempts", opts->refine.max_attempts,
                  "l: try at most this many steps in each key-frame search, nearest to the "
                  "failure first; 0 = every candidate")
      ->capture_default_str()
      ->check(non_negative_number());
  sub->add_option("--min-margin", opts->refine.min_margin,
                  "a label whose two most probable classes differ by less than P is uncertain: "
                  "an uncertain ⊨ is not presented as coherent, an uncertain ⊥ does not replace "
                  "the text before the search; 0 trusts every label")
      ->capture_default_str()
      ->check(number_in_range(0.0, 1.0));
  sub->callback([opts] {
    explain::ExplainSummary s = explain::run_explain(*opts);
    if (!s.warning.empty()) std::fprintf(stderr, "explain: warning: %s\n", s.warning.c_str());
    if (opts->all) {
      std::string counts;
      for (const auto& [outcome, n] : s.outcomes) {
        counts += (counts.empty() ? "" : ", ") + outcome + " " + std::to_string(n);
      }
      std::fprintf(stderr, "explain: %d episodes: %s; %d classifications; wrote %s\n", s.episodes,
                   counts.c_str(), s.classifications,
                   display_path(opts->out, "summary.{json,html}").c_str());
      if (opts->rules_first) {
        std::fprintf(stderr,
                     "explain: rules first: %d pairs labelled by the rule checker, %d by "
                     "the model\n",
                     s.rule_labels, s.model_labels);
      }
      std::fputs(s.score.c_str(), stdout);
      return;
    }
    if (s.found) {
      std::fprintf(stderr, "explain: ⊨ (%s) %s\n", s.outcome.c_str(), s.preview.c_str());
    } else {
      std::fprintf(stderr,
                   "explain: no coherent explanation found (%s); presenting the template as the "
                   "fallback (classifier: %s): %s\nexplain: %s\n",
                   s.reason.c_str(), s.verdict.c_str(), s.outcome.c_str(), s.preview.c_str());
    }
    std::fprintf(stderr, "explain: %d classifications; wrote %s\n", s.classifications,
                 display_path(opts->out, "explanation.{json,svg,html}").c_str());
  });
}

}  // namespace cohex::cli
