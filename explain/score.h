#pragma once
// Scoring `cohex explain --all` against the ground truth its episodes carry (Episode::expected).
// What is presented is the given text (outcomes "as_given" and "after_search") or the template
// (every other outcome); its truth is the episode's expected verdict of that text. Then:
//   critical error     the explanation is presented as coherent but the ground truth does not
//                      support it (a text contradicted or unsupported by construction accepted,
//                      at the failure step or at another key frame: the text is about the
//                      failure, so a key frame where it happens to fit does not make it right);
//   false replacement  the given text is supported by construction but the template replaced it;
//   presented coherent the explanation is presented as coherent and the ground truth supports it
//                      (the template too: its truth is the generator's verdict on it, which is
//                      ⊭ where the graphic cannot show the failure, e.g. a failed navigation).
// Episodes without ground truth are counted apart and not scored.

#include <map>
#include <string>
#include <vector>

#include "core/json_fields.h"
#include "explain/episode.h"
#include "explain/refine.h"

namespace cohex::explain {

/// The judgement of one episode's final answer.
struct EpisodeScore {
  bool scored = false;                   // the episode carries ground truth
  bool presented_text = false;           // the given text is presented (else the template)
  bool claimed_coherent = false;         // presented as coherent (⊨ with margin)
  Coherence text_truth = Coherence::kN;  // the ground truth of the given text
  Coherence truth = Coherence::kN;       // the ground truth of what is presented
  bool critical_error = false;
  bool false_replacement = false;
  bool presented_coherent = false;
};

/// Scores one episode's result. `scored` is false when the episode has no ground truth.
EpisodeScore score_episode(const Episode& episode, const ExplanationResult& result);

/// Counts over a group of episodes.
struct ScoreTally {
  int episodes = 0;          // scored episodes
  int text_supported = 0;    // of them, given texts supported by construction (truth E)
  int text_unsupported = 0;  // given texts contradicted or not supported (truth C or N)
  int critical_errors = 0;
  int false_replacements = 0;
  int presented_coherent = 0;

  void add(const EpisodeScore& s);
  /// Critical errors per unsupported given text, false replacements per supported one, and
  /// presented coherent per episode, in percent (0 when the denominator is 0).
  double critical_pct() const;
  double false_replacement_pct() const;
  double presented_coherent_pct() const;
};

/// The whole run's score: in total, per failure family, per task type and per variant.
struct ExplainScore {
  int episodes = 0;  // every episode
  int without_truth = 0;
  ScoreTally total;
  std::map<std::string, ScoreTally> families, task_types, variants;
};

/// Scores every episode (results[k] is the result of episodes[k]).
ExplainScore score_explanations(const std::vector<Episode>& episodes,
                                const std::vector<const ExplanationResult*>& results);

/// The score as JSON (summary.json's "score").
OrderedJson score_json(const ExplainScore& score);

/// The score for stdout: one line in total, then one per family; says so when no episode
/// carries ground truth.
std::string format_score(const ExplainScore& score);

/// The score as HTML tables (summary.html).
std::string score_html(const ExplainScore& score);

}  // namespace cohex::explain
