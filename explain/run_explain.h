#pragma once
// `cohex explain`: reads one episode, composes and refines its explanation
// with a trained classifier, and writes explanation.json, explanation.svg and
// explanation.html into one folder, atomically. With --all it does so for
// every episode of the file, one sub-folder each, with a summary of the outcomes
// (summary.json, summary.html) beside them.

#include <map>
#include <string>

#include "core/json_fields.h"
#include "explain/refine.h"
#include "model/quantize.h"

namespace cohex::explain {

/// What `cohex explain` was asked to do.
struct ExplainOptions {
  std::string episode;   // episode JSON (one object or an array, as `datagen --episodes`)
  int index = 0;         // which episode of the file (0-based)
  bool all = false;      // every episode: --out/episode-K/ each, and summary.{json,html}
  std::string model;     // Hugging Face model folder with NLI label names
  std::string out;       // output folder (replaced atomically; core/output_dir.h rule)
  bool force = false;    // --force: replace a folder that is not a previous explain output
  int max_length = 512;  // truncation length of each pair, special tokens included
  model::Quantize quantize = model::Quantize::kNone;  // the model's Linear layers (quantize.h)
  RefineOptions refine;                               // search settings
  bool rules_first = false;      // --rules-first: the rule checker labels every pair it reads, the
                                 // model the rest (as `cohex eval --rules-first`)
  bool rules_free_text = false;  // --free-text: with rules_first, the rule checker also reads
                                 // free text by its cues
};

/// What a run produced (for the command's summary line).
struct ExplainSummary {
  bool found = false;   // a coherent (⊨ with margin) explanation was found
  std::string outcome;  // Refined::outcome ("as_given", ..., "fallback")
  std::string verdict;  // the classifier's verdict on what is presented ("E", or "E, uncertain:
                        // margin 0.024 < 0.1" when its margin was too small)
  std::string text;     // the presented text
  std::string preview;  // its first words (at most ~200 bytes), for the summary line
  std::string reason;   // why no coherent one was found (the template was presented)
  std::string warning;  // degeneracy_warning of the run's classifications ("" for none)
  int classifications = 0;
  int episodes = 1;                     // episodes explained (--all: the file's)
  std::map<std::string, int> outcomes;  // Refined::outcome -> episodes (--all)
  std::string score;                    // --all: the score against the ground truth, for stdout
  std::string score_html;               // --all: the same as HTML tables, for summary.html
  int rule_labels = 0;                  // --rules-first: pairs the rule checker labelled
  int model_labels = 0;                 // pairs the model labelled
};

/// summary.html of --all from its summary.json object (episode_file is taken from `options`,
/// and --min-margin, which the notation "E?" refers to): the outcome counts, one row per
/// episode linking to its page, the model warning when there is one, and the notation of the
/// table explained beneath it; `score_part` (score_html of the run) after the outcome counts.
std::string summary_html(const ExplainOptions& options,
                         const OrderedJson& summary,
                         const std::string& score_part = "");

/// The three files of one explained episode, as text.
struct ExplanationFiles {
  std::string json;  // explanation.json
  std::string svg;   // explanation.svg
  std::string html;  // explanation.html
};

/// The files `cohex explain` writes for `result` of `episode`: explanation.json records
/// `options` (model, episode file, max length, search settings), `index` and `warning` (a
/// degenerate model, degeneracy_warning; "" for none), which also goes on the figure and page.
/// Also what `cohex serve`'s /v1/explain answers.
ExplanationFiles render_explanation(const Episode& episode,
                                    const ExplanationResult& result,
                                    const ExplainOptions& options,
                                    int index,
                                    const std::string& warning);

/// Runs the whole command. UserError (exit 2) on a bad episode file, index or model folder.
ExplainSummary run_explain(const ExplainOptions& options);

}  // namespace cohex::explain
