// Fuzz target: a predictions file (predictions.jsonl, the hand-over from predict/rules to eval),
// through parse_predictions_jsonl (read_predictions_jsonl without the file read) against three
// data rows, as eval reads it.
// Invariant: a UserError naming the file, or exactly one label per data row.

#include "eval/predictions_file.h"
#include "fuzz/fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace cohex;
  static const std::vector<PairRecord> rows = {
      {"boilWater-1_a", "boil water", "plan", "To boil water, robot has this plan - move to pot.",
       "The pot was dropped.", "N"},
      {"boilWater-1_a", "boil water", "observation", "Robot sees pot (empty).",
       "The pot was empty.", "E"},
      {"makeCoffee-2_b", "make coffee", "plan", "To make coffee, robot has this plan - wait.",
       "The robot never moved.", "C"}};
  const std::string path = "predictions.jsonl";
  fuzz::accepted(path, [&] {
    fuzz::check(
        eval::parse_predictions_jsonl(fuzz::bytes_of(data, size), path, rows).size() == rows.size(),
        "not one prediction per data row");
  });
  return 0;
}
