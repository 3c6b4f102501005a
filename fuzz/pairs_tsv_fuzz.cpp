// Fuzz target: a split file (train/val/test .tsv, or the same pairs as JSON Lines), through
// parse_labelled_pairs as train, eval and split read them, and the two-column premise/hypothesis
// TSV of predict and tokenize (parse_two_column_tsv).
// Invariant: a UserError naming the file, or records with a valid label and premise_type that
// survive a round trip through format_pairs_tsv unchanged.

#include "core/labels.h"
#include "core/pair_record.h"
#include "fuzz/fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace cohex;
  const std::string source = "train.tsv";
  const std::string text = fuzz::bytes_of(data, size);
  fuzz::accepted(source, [&] {
    const std::vector<PairRecord> pairs = parse_labelled_pairs(text, source);
    for (const PairRecord& p : pairs) {
      fuzz::check(parse_coherence(p.label).has_value(), "a record with label " + p.label);
      fuzz::check(
          p.premise_type.empty() || p.premise_type == "plan" || p.premise_type == "observation",
          "a record with premise_type " + p.premise_type);
    }
    // A split TSV needs every column; JSON Lines may leave premise_type out.
    for (const PairRecord& p : pairs) {
      if (p.premise_type.empty()) return;
    }
    const std::vector<PairRecord> again = parse_pairs_tsv(format_pairs_tsv(pairs), "again.tsv");
    fuzz::check(again.size() == pairs.size(), "the round trip changed the number of pairs");
    for (size_t i = 0; i < pairs.size(); ++i) {
      fuzz::check(format_pairs_tsv({again[i]}) == format_pairs_tsv({pairs[i]}),
                  "the round trip changed pair " + std::to_string(i));
    }
  });
  fuzz::accepted(source, [&] {
    const TextPairRows rows = parse_two_column_tsv(text, source);
    fuzz::check(rows.matched || rows.pairs.empty(), "rows without the premise/hypothesis header");
  });
  return 0;
}
