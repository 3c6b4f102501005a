#include "explain/rules_classifier.h"

namespace cohex::explain {

RulesFirstClassifier::RulesFirstClassifier(PairClassifier& model, const RulesFirstOptions& options)
    : model_(model) {
  check_.free_text = options.free_text;
}

PairLabel RulesFirstClassifier::classify(const std::string& premise,
                                         const std::string& hypothesis) {
  ++model_labels_;
  return model_.classify(premise, hypothesis);
}

PairLabel RulesFirstClassifier::classify_premise(const std::string& premise,
                                                 const std::string& hypothesis,
                                                 PremiseKind kind) {
  if (kind == PremiseKind::kOther) return classify(premise, hypothesis);
  PairRecord pair;
  pair.premise_type = kind == PremiseKind::kPlan ? "plan" : "observation";
  pair.premise = premise;
  pair.hypothesis = hypothesis;
  const rules::RuleCheck check = rules::check_pair(pair, check_);
  if (!check.label) {
    ++model_labels_;
    return model_.classify(premise, hypothesis);
  }
  ++rule_labels_;
  PairLabel out;
  out.label = *check.label;
  out.probs[static_cast<size_t>(out.label)] = 1.0;
  out.model_label = to_string(out.label);
  out.source = LabelSource::kRules;
  out.rule_reason = check.reason;
  return out;
}

}  // namespace cohex::explain
