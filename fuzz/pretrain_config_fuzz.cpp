// Fuzz target: a pre-training config (configs/pretrain/*.json), through load_pretrain_config as
// `cohex pretrain` reads it.
// Invariant: a UserError naming the file, or a config that to_json spells out and
// parse_pretrain_config reads back to the same document.

#include "core/json_fields.h"
#include "fuzz/fuzz_util.h"
#include "train/pretrain_options.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace cohex;
  const auto path = fuzz::write_input("pretrain.json", data, size).string();
  // The steps of load_pretrain_config (read, parse, resolve paths), with the round trip checked
  // before the paths are resolved: fuzzed paths seldom name files that exist.
  fuzz::accepted(path, [&] {
    const Json spelt = train::to_json(train::parse_pretrain_config(read_json_file(path), path));
    const Json again = train::to_json(train::parse_pretrain_config(spelt, "again.json"));
    fuzz::check(again == spelt, "the spelt-out config reads back differently");
  });
  fuzz::accepted(path, [&] { train::load_pretrain_config(path, {}); });
  return 0;
}
