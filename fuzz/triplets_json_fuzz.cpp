// Fuzz target: a RoboFail / CounterFactual dataset (the authors' triplet JSON), through
// parse_triplets_json, the reader of read_triplets_json (split, stats, datagen) without the
// file read.
// Invariant: a UserError naming the file, or triplets that validate and survive a round trip
// through format_triplets_json unchanged.

#include "data/dataset.h"
#include "fuzz/fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace cohex;
  const std::string path = "RoboFail.json";
  fuzz::accepted(path, [&] {
    const std::vector<data::Triplet> triplets =
        data::parse_triplets_json(fuzz::bytes_of(data, size), path);
    const std::string text = data::format_triplets_json(triplets);
    const std::vector<data::Triplet> again = data::parse_triplets_json(text, "again.json");
    fuzz::check(again.size() == triplets.size(), "the round trip changed the number of triplets");
    for (size_t i = 0; i < triplets.size(); ++i) {
      data::validate_triplet(triplets[i], path);
      fuzz::check(
          data::format_triplets_json({again[i]}) == data::format_triplets_json({triplets[i]}),
          "the round trip changed triplet " + std::to_string(i));
    }
  });
  return 0;
}
