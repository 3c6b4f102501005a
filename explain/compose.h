#pragma once
// Composition of a multimodal explanation (paper Sec. III-B). A multimodal
// explanation is a list of l unimodal explanations, each rendered as text (the plan premise,
// the observation premise, the textual explanation, ...). Pairs of them are classified by an
// NLI-style classifier and the pair labels compose by the paper's rule: ⊥ if any pair is ⊥;
// else ⊨ if any pair is ⊨; else ⊭. In the general form each explanation in turn is the
// hypothesis against every other one, P(l, 2) = l(l-1) ordered comparisons; since one ⊥
// decides the composition, the comparisons stop at the first ⊥.

#include <array>
#include <string>
#include <vector>

#include "core/labels.h"

namespace cohex::explain {

/// Who labelled a pair: the trained model, or the rule checker (explain --rules-first).
enum class LabelSource { kModel, kRules };

/// "model" or "rules".
const char* to_string(LabelSource source);

/// What a classifier says about one (premise, hypothesis) pair.
struct PairLabel {
  Coherence label = Coherence::kN;  // ⊥ / ⊨ / ⊭
  std::array<double, 3> probs{};    // P(C), P(E), P(N) (Coherence order); one-hot for a rule label
  std::string model_label;          // the model's own label name ("entailment", ...)
  LabelSource source = LabelSource::kModel;  // who labelled the pair
  std::string rule_reason;  // the rule checker's reason (source kRules); empty otherwise
};

/// What a premise renders: the plan E^π, an observation E^O, or something else (a textual
/// explanation as premise in the general form).
enum class PremiseKind { kOther, kPlan, kObservation };

/// The kind of a premise from its explanation's name: "E^pi_…" plan, "E^O_…" observation.
PremiseKind premise_kind_of(const std::string& name);

/// The classifier as the composition sees it: an interface, so that tests can script it and
/// a trained model (ModelClassifier) can stand behind it.
class PairClassifier {
 public:
  virtual ~PairClassifier() = default;
  /// Classifies one (premise, hypothesis) pair.
  virtual PairLabel classify(const std::string& premise, const std::string& hypothesis) = 0;
  /// Classifies a pair whose premise is of `kind`. A classifier that reads the premise's kind
  /// (the rule checker, RulesFirstClassifier) overrides it; by default it is classify().
  virtual PairLabel classify_premise(const std::string& premise,
                                     const std::string& hypothesis,
                                     PremiseKind kind) {
    (void)kind;
    return classify(premise, hypothesis);
  }
};

/// One unimodal explanation as text.
struct Explanation {
  std::string name;  // e.g. "E^pi_3", "E^O_3", "E^t"
  std::string text;  // what the classifier reads
};

/// One ordered comparison: explanations[premise] as premise, explanations[hypothesis] as
/// hypothesis.
struct Comparison {
  int premise = 0;
  int hypothesis = 0;
};

/// One classification that was made, with its inputs.
struct Classified {
  std::string premise_name;
  std::string hypothesis_name;
  std::string premise;
  std::string hypothesis;
  PairLabel result;
};

/// The outcome of composing.
struct Composition {
  Coherence verdict = Coherence::kN;   // compose() of the labels obtained
  std::vector<Classified> classified;  // in order; fewer than planned when stopped early
  int planned = 0;                     // comparisons asked for
  bool stopped_early = false;          // a ⊥ ended it before the last comparison
};

/// The P(l, 2) ordered comparisons of the general form: hypothesis 0 against premises 1..l-1,
/// then hypothesis 1 against 0, 2, .., l-1, and so on.
std::vector<Comparison> all_ordered_comparisons(int l);

/// Classifies `comparisons` in order, stopping at the first ⊥, and composes the labels by the
/// paper's rule (cohex::compose). Throws std::invalid_argument on an index out of range or a
/// comparison of an explanation with itself.
Composition compose_comparisons(PairClassifier& classifier,
                                const std::vector<Explanation>& explanations,
                                const std::vector<Comparison>& comparisons);

/// The general form: compose_comparisons over all_ordered_comparisons(l).
Composition compose_all(PairClassifier& classifier, const std::vector<Explanation>& explanations);

/// The paper's form for E^m = (E^t, E^g) with E^g = E^π ∪ E^O: the graphic parts as premises
/// and the text as hypothesis — (E^π, E^t), then (E^O, E^t) — composed with early stopping.
Composition compose_graphic_text(PairClassifier& classifier,
                                 const Explanation& plan,
                                 const Explanation& observation,
                                 const Explanation& text);

}  // namespace cohex::explain
