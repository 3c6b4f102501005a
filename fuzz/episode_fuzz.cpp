// Fuzz target: an episode file of `cohex explain` (one episode object or an array of them),
// through count_episodes and read_episode for each index, as the command reads it.
// Invariant: a UserError naming the file, or episodes whose failure step lies in the plan and
// with a scene graph after each step up to the failure.

#include "explain/episode.h"
#include "fuzz/fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace cohex;
  const auto path = fuzz::write_input("episode.json", data, size);
  fuzz::accepted(path.string(), [&] {
    const int n = explain::count_episodes(path);
    for (int i = 0; i < n && i < 64; ++i) {
      const explain::Episode e = explain::read_episode(path, i);
      fuzz::check(e.failure_step >= 0 && e.failure_step < static_cast<int>(e.plan.size()),
                  "an episode whose failure step is not a plan step");
      fuzz::check(e.after.size() > static_cast<size_t>(e.failure_step),
                  "an episode without a scene graph after each step up to the failure");
    }
  });
  return 0;
}
