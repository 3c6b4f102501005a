#pragma once
// The rule checker first (`cohex explain --rules-first`), as `cohex eval --rules-first` does for
// a test set: every (premise, text) pair whose text the rule checker reads (the paper's rules,
// Sec. IV-A, over the authors' and cohex's templates, and free text with the free-text cues)
// gets the rule label; the trained model labels the rest. Each label says which of the two gave
// it (PairLabel::source) and, for a rule label, the rule's reason.

#include "explain/compose.h"
#include "rules/rule_checker.h"

namespace cohex::explain {

/// How the rule checker reads the pairs it is given.
struct RulesFirstOptions {
  bool free_text = false;  // also read explanations no template matches (free-text cues)
};

/// A PairClassifier that asks the rule checker first and `model` for the pairs it does not read.
/// A rule label is certain: its probabilities are one-hot (margin 1). A premise that is neither
/// a plan nor an observation goes to the model.
class RulesFirstClassifier : public PairClassifier {
 public:
  RulesFirstClassifier(PairClassifier& model, const RulesFirstOptions& options);

  /// Without the premise's kind the rule checker cannot read the pair: the model labels it.
  PairLabel classify(const std::string& premise, const std::string& hypothesis) override;
  PairLabel classify_premise(const std::string& premise,
                             const std::string& hypothesis,
                             PremiseKind kind) override;

  int rule_labels() const { return rule_labels_; }    // pairs the rule checker labelled
  int model_labels() const { return model_labels_; }  // pairs left to the model

 private:
  PairClassifier& model_;
  rules::RuleCheckOptions check_;
  int rule_labels_ = 0;
  int model_labels_ = 0;
};

}  // namespace cohex::explain
