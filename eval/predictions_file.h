#pragma once
// Predictions files (JSON Lines), the hand-over between a model run and the evaluator: one
// object per data row, in the data's order.

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "core/labels.h"
#include "core/pair_record.h"

namespace cohex::eval {

/// One predicted row, as written to predictions.jsonl.
struct PredictionRow {
  Coherence label = Coherence::kN;  // the predicted coherence label
  // Probabilities of C, E, N (Coherence's order) when the row came from a model; written as
  // {"C": p, "E": p, "N": p}.
  std::optional<std::array<double, kNumCoherence>> probs;
  // Set by `cohex eval --rules-first` (a hybrid of the rule checker and a model): whether the
  // rule checker read the pair, what decided (or why it was not read), and the model's or
  // file's label that the rule label replaced; written as "rule_read", "rule_reason" and
  // "fallback_label".
  struct RuleOverride {
    bool read = false;                   // the rule checker read the pair: label is its
    std::string reason;                  // rules::RuleCheck::reason
    Coherence fallback = Coherence::kN;  // the label without the rule checker
  };
  std::optional<RuleOverride> rule;
};

/// Parses a predictions file against the rows it predicts.
///
/// Each non-empty line is a JSON object with "label" (exactly "E", "N" or "C") and optionally
/// "task_id" and "premise_type", which must then equal those of the data row of the same
/// position, and "probs"/"logits"/"model_label" (`cohex predict`) and "rule_read"/"rule_reason"
/// (`cohex rules`) and "fallback_label" (`cohex eval --rules-first`), accepted and ignored: the
/// metrics need only labels. Other keys are rejected. Blank lines are allowed only at the end. A
/// missing or extra line, a mismatch or a malformed line is a UserError naming `source` and the
/// line number.
std::vector<Coherence> parse_predictions_jsonl(const std::string& text,
                                               const std::string& source,
                                               const std::vector<PairRecord>& data);

/// Reads a predictions file (see parse_predictions_jsonl). A file of another kind (triplets,
/// pairs, a TSV, ...: core/file_kind.h) is refused naming the kind found and what `role` (the
/// flag, e.g. "--predictions"; may be empty) expects; a missing path is "<role> <path>: no such
/// file".
std::vector<Coherence> read_predictions_jsonl(const std::string& path,
                                              const std::vector<PairRecord>& data,
                                              const std::string& role = "");

/// Formats predictions as JSON Lines: {"task_id", "premise_type", "label", "probs"?,
/// "rule_read"?, "rule_reason"?, "fallback_label"?} per row,
/// so that the file can be checked against its data when read back.
std::string format_predictions_jsonl(const std::vector<PairRecord>& data,
                                     const std::vector<PredictionRow>& predictions);

}  // namespace cohex::eval
