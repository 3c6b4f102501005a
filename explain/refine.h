#pragma once
// Coherent explanation generation (paper Sec. III-C, issue 9 item 4). The base explanation of a
// failure at step i is E^m = (E^t, E^π_i ∪ E^{O_i}). Its composed verdict decides what is
// presented:
//   ⊨  the explanation as it is;
//   ⊭  the text is not supported by the graphic of step i: search the other time steps — only
//      the key frames, where the scene graph changed — for a graphic E^g' ⊨ E^t, nearest to the
//      failure first; if none composes to ⊨, fall back to a step where one graphic part alone
//      supports the text (E^π_j ⊨ E^t or E^{O_j} ⊨ E^t);
//   ⊥  the text is contradicted: replace it by the paper's template "The robot failed to
//      complete [TASK] because it was unable to perform [ACTION] at [TIME]" filled from the
//      episode, and check again (a ⊭ then goes through the key-frame search with the new text).
// Every classification is recorded with its probabilities, and so is every step searched.

#include <optional>
#include <string>
#include <vector>

#include "core/json_fields.h"
#include "explain/compose.h"
#include "explain/episode.h"

namespace cohex::explain {

/// How the search runs.
struct RefineOptions {
  bool key_frames_only = true;  // search only key frames (the paper); false: every step
  bool fallback_single = true;  // allow the fallback to one graphic part alone
};

/// One time step checked against a text.
struct StepCheck {
  int step = -1;
  std::string phase;  // "base", "search", "template", "template-search", "fallback"
  std::string text;   // the hypothesis E^t checked
  Composition composition;
};

/// The explanation finally presented.
struct Refined {
  int step = -1;        // the time step whose graphic is shown
  std::string graphic;  // "plan+observation", "plan" or "observation"
  std::string text;     // the textual explanation presented
  std::string how;      // "kept", "key-frame search", "fallback", "template"
  Coherence verdict = Coherence::kE;
  std::vector<Classified> support;  // the classifications that make it ⊨
};

/// The whole run.
struct ExplanationResult {
  int failure_step = -1;        // i
  std::vector<int> key_frames;  // of the episode
  std::string base_text;        // E^t
  Coherence base_verdict = Coherence::kN;
  std::optional<std::string> template_text;  // the replacement text when the base was ⊥
  std::vector<StepCheck> checks;             // every check, in order (base first)
  std::vector<int> searched;                 // steps searched by the key-frame search, in order
  std::vector<int> skipped;                  // steps left out of the search (not key frames)
  std::optional<Refined> refined;            // the coherent explanation, if one was found
  std::string reason;                        // why none was found (when refined is empty)
  int classifications = 0;                   // number of classifier calls
};

/// Runs the composition and refinement for `episode` with `classifier`.
ExplanationResult explain_episode(const Episode& episode,
                                  PairClassifier& classifier,
                                  const RefineOptions& options = {});

/// The steps the key-frame search visits for a failure at step `failure`: `candidates` other
/// than `failure`, nearest to it first (earlier first on ties). Exposed for tests.
std::vector<int> search_order(const std::vector<int>& candidates, int failure);

/// The result as JSON (explanation.json): the episode's identity, the base and refined
/// explanations, every check with every classification and its probabilities, the steps
/// searched and skipped, and the final verdict or the reason none was found.
OrderedJson result_json(const Episode& episode, const ExplanationResult& result);

}  // namespace cohex::explain
