#pragma once
// `cohex explain` (issue 9, item 5): reads one episode, composes and refines its explanation
// with a trained classifier, and writes explanation.json, explanation.svg and
// explanation.html into one folder, atomically.

#include <string>

#include "explain/refine.h"

namespace cohex::explain {

/// What `cohex explain` was asked to do.
struct ExplainOptions {
  std::string episode;   // episode JSON (one object or an array, as `datagen --episodes`)
  int index = 0;         // which episode of the file (0-based)
  std::string model;     // Hugging Face model folder with NLI label names
  std::string out;       // output folder (replaced atomically; core/output_dir.h rule)
  bool force = false;    // --force: replace a folder that is not a previous explain output
  int max_length = 512;  // truncation length of each pair, special tokens included
  RefineOptions refine;  // search settings
};

/// What a run produced (for the command's summary line).
struct ExplainSummary {
  bool found = false;   // a coherent (⊨ with margin) explanation was found
  std::string outcome;  // Refined::outcome ("as_given", ..., "fallback")
  std::string verdict;  // the classifier's verdict on what is presented
  std::string text;     // the presented text
  std::string preview;  // its first words (at most ~200 bytes), for the summary line
  std::string reason;   // why no coherent one was found (the template was presented)
  int classifications = 0;
};

/// Runs the whole command. UserError (exit 2) on a bad episode file, index or model folder.
ExplainSummary run_explain(const ExplainOptions& options);

}  // namespace cohex::explain
