// Fuzz target: a generator config (configs/datagen/*.json), through read_generator_config as
// `cohex datagen` reads it.
// Invariant: a UserError naming the file, or a config.

#include "fuzz/fuzz_util.h"
#include "generator/generator.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace cohex;
  const auto path = fuzz::write_input("datagen.json", data, size).string();
  fuzz::accepted(path, [&] { generator::read_generator_config(path); });
  return 0;
}
