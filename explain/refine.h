#pragma once
// Coherent explanation generation (paper Sec. III-C). The base explanation of
// a failure at step i is E^m = (E^t, E^π_i ∪ E^{O_i}). Its composed verdict decides what is
// presented:
//   ⊨  the explanation as it is;
//   ⊭  the text is not supported by the graphic of step i: search the other time steps — only
//      the key frames, where the scene graph changed, before the failure and after it when the
//      episode goes on — for a graphic E^g' ⊨ E^t, nearest to the failure first; if none
//      composes to ⊨, a step where one graphic part alone supports the text; failing that, the
//      template below;
//   ⊥  the text is contradicted: replace it by the paper's template "The robot failed to
//      complete [TASK] because it was unable to perform [ACTION] at [TIME]" filled from the
//      episode, and check again (a ⊭ then goes through the key-frame search with the new text).
// The template is filled from the execution record itself, the safe fallback: when nothing
// else is coherent it is presented whatever the classifier says of it, marked as the fallback
// with that verdict. A searched step j shows E^{O_j}, but its plan premise stays E^π_i, the plan
// up to the failure: the claim is about the failure, and a plan cut at j < i would no longer
// hold the steps it names (nor would the plan after i be "the plan until the failure").
// A label whose two most probable classes are closer than RefineOptions::min_margin is
// uncertain: such a ⊨ is not presented as coherent and such a ⊥ does not by itself replace the
// text (the search runs first). Every classification is recorded with its probabilities, and
// so is every step searched and the premises each check used.

#include <optional>
#include <string>
#include <vector>

#include "core/json_fields.h"
#include "explain/compose.h"
#include "explain/episode.h"

namespace cohex::explain {

/// How the search runs.
struct RefineOptions {
  bool key_frames_only = true;       // search only key frames (the paper); false: every step
  bool fallback_single = true;       // allow the fallback to one graphic part alone
  bool search_after_failure = true;  // also search steps after the failure (when executed)
  int max_attempts = 0;              // l: at most this many steps per search (0 = all)
  double min_margin = 0.1;           // P(top) - P(second) below this makes a label uncertain
};

/// Which part of the refinement a check belongs to.
enum class CheckPhase {
  kBase,            // "base": the given text at the failure step
  kSearch,          // "search": the given text at another key frame
  kTemplate,        // "template": the template at the failure step
  kTemplateSearch,  // "template-search": the template at another key frame
  kSinglePart,      // "single-part": the scene sub-graph alone against the text
};

/// The name explanation.json and explanation.html give the phase.
const char* to_string(CheckPhase phase);

/// One time step checked against a text.
struct StepCheck {
  int step = -1;       // the step whose observation E^{O_j} was the premise
  int plan_step = -1;  // the plan premise E^π: steps 0..plan_step (the failure step)
  CheckPhase phase = CheckPhase::kBase;
  std::string text;  // the hypothesis E^t checked
  Composition composition;
  bool certain = true;  // a label carrying the verdict has a margin >= min_margin
  double margin = 0;    // the largest margin among the labels carrying the verdict
};

/// Which parts of the graphic the presented explanation was judged with.
enum class GraphicParts {
  kPlanAndObservation,  // "plan+observation": E^π_i and E^{O_j} composed
  kPlan,                // "plan": the plan alone supports the text
  kObservation,         // "observation": the scene sub-graph alone supports it
};

/// How the presented explanation was found.
enum class Resolution {
  kKept,                // "kept": the given text, supported at the failure step
  kKeyFrameSearch,      // "key-frame search": the given text, supported at another key frame
  kSinglePart,          // "single part": the given text, supported by one graphic part alone
  kTemplate,            // "template": the template, supported at the failure step
  kTemplateSearch,      // "template + key-frame search": the template, at another key frame
  kTemplateSinglePart,  // "template single part": the template, by one graphic part alone
  kTemplateFallback,    // "template fallback": the template, whatever the classifier says
};

/// What a run presented, as summary.json counts it.
enum class Outcome {
  kAsGiven,      // "as_given": the given text as it was (⊨ with margin)
  kAfterSearch,  // "after_search": the given text, found by the search (⊨ with margin)
  kByTemplate,   // "by_template": the template (⊨ with margin)
  kUncertain,    // "uncertain": the fallback, judged ⊨ below the margin
  kFallback,     // "fallback": the template, judged ⊭ or ⊥
};

/// The names explanation.json, summary.json and the figures use (in the comments above).
const char* to_string(GraphicParts parts);
const char* to_string(Resolution how);
const char* to_string(Outcome outcome);

/// Every outcome, in the order the summary lists them.
const std::vector<Outcome>& all_outcomes();

/// The explanation finally presented (always one: the template is the last resort).
struct Refined {
  int step = -1;       // the time step whose scene sub-graph is shown
  int plan_step = -1;  // the plan shown: steps 0..plan_step
  GraphicParts graphic = GraphicParts::kPlanAndObservation;  // the parts that carried it
  std::string text;                                          // the textual explanation presented
  Resolution how = Resolution::kKept;                        // how it was found
  Outcome outcome = Outcome::kAsGiven;                       // what summary.json counts it as
  Coherence verdict = Coherence::kE;  // the classifier's composed verdict on what is presented
  bool coherent = true;               // ⊨ with margin: not the fallback
  double margin = 0;                  // the margin of the label that carried the verdict
  std::vector<Classified> support;    // the classifications behind the verdict
};

/// The whole run.
struct ExplanationResult {
  int failure_step = -1;        // i
  std::vector<int> key_frames;  // of the episode
  std::string base_text;        // E^t
  Coherence base_verdict = Coherence::kN;
  bool base_certain = true;                  // the base verdict had the margin
  double base_margin = 0;                    // the margin of the base verdict
  double min_margin = 0.1;                   // RefineOptions::min_margin of the run
  std::optional<std::string> template_text;  // the template, when it was tried
  std::vector<StepCheck> checks;             // every check, in order (base first)
  std::vector<int> searched;                 // steps searched by the key-frame search, in order
  std::vector<int> skipped;                  // steps left out of the search (not key frames)
  std::optional<Refined> refined;            // what is presented
  std::string reason;       // why nothing coherent was found (when refined is the fallback)
  int classifications = 0;  // classifications in the checks
  int model_calls = 0;      // classifier calls (a pair checked twice is classified once)
};

/// P(top) - P(second) of a label's probabilities.
double label_margin(const PairLabel& label);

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
