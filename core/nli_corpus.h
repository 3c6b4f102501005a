#pragma once
// Natural-language-inference corpora as coherence pairs: the paper's model owes its last +0.20
// macro-F1 to MNLI pre-training (Table I: generically pre-trained DeBERTa-v3-base 0.67,
// NLI-pre-trained 0.87), and cohex ships no NLI corpus. A user who has one on disk gives it to
// `cohex recipe` (key "nli_corpora") in the JSON Lines layout its authors ship; this reader
// turns it into the pairs every trainer reads.
// The three labels are the paper's (Sec. III): entailment ⊨ E, neutral ⊭ N, contradiction ⊥ C.
//
// Accepted per line (one JSON object; other fields, e.g. MNLI's parse trees, are ignored):
//   MNLI, SNLI   "sentence1", "sentence2", "gold_label" (entailment | neutral | contradiction;
//                "-" = the annotators did not agree: skipped and counted), id "pairID"
//   ANLI         "premise", "hypothesis", "label" (e | n | c), id "uid"
//   cohex pairs  "premise", "hypothesis", "label" (E | N | C), id "task_id"
// Numeric labels are refused: Hugging Face's exports number the classes differently per dataset
// (GLUE MNLI 0 = entailment, ANLI's own files use letters), so a number cannot be read safely.

#include <cstdint>
#include <string>
#include <vector>

#include "core/pair_record.h"

namespace cohex {

/// The pairs of an NLI corpus, and how many lines carried no gold label.
struct NliCorpus {
  std::vector<PairRecord> pairs;  // task_id "nli:<id>" (or "nli:<file>:<line>"), task_type
                                  // the line's "task_type" or "nli", premise_type "" (neither
                                  // plan nor observation)
  int64_t skipped = 0;            // lines whose gold label was "-" or "" (no consensus)
};

/// Parses NLI JSON Lines (layouts above). Errors are UserErrors naming `source`, the line and
/// the field; a text without any labelled pair is an error.
NliCorpus parse_nli_jsonl(const std::string& text, const std::string& source);

/// Reads an NLI JSON Lines file (see parse_nli_jsonl).
NliCorpus read_nli_corpus(const std::string& path);

}  // namespace cohex
