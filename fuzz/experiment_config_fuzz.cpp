// Fuzz target: an experiment config (experiments/*.json), through load_experiment_config as
// `cohex experiment` reads it (systems inline; a system file it names is read too).
// Invariant: a UserError naming the file, or a config with at least one system and one seed.

#include "fuzz/fuzz_util.h"
#include "pipeline/experiment_config.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace cohex;
  const auto path = fuzz::write_input("experiment.json", data, size).string();
  fuzz::accepted(path, [&] {
    const pipeline::ExperimentConfig c = pipeline::load_experiment_config(path);
    fuzz::check(!c.systems.empty() && !c.seeds.empty(), "a config without systems or seeds");
  });
  return 0;
}
