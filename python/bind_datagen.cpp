// cohex._cohex, datagen: `cohex datagen` (run_datagen, the same code and file) and the distinct
// space `cohex data stats CONFIG` prints.

#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <optional>
#include <string>
#include <vector>

#include "generator/generator.h"
#include "generator/scale.h"
#include "python/bindings.h"

namespace cohex::python {

namespace {

// What one datagen run is asked (the flags of `cohex datagen`).
struct DatagenArgs {
  std::string config;                           // --config
  std::string out;                              // --out
  std::optional<uint64_t> seed;                 // --seed
  std::optional<int> count;                     // --count
  std::vector<std::string> exclude_task_types;  // --exclude-task-types
  bool episodes = false;                        // --episodes
  std::string seed_episodes;                    // --seed-episodes
  bool allow_fewer = false;                     // --allow-fewer
  int workers = 1;                              // --workers
  int shard = 0;                                // --shard K/N: K
  int shards = 1;                               // --shard K/N: N
};

// The run's report as a dict: requested, generated, rejected (reason -> count), warnings,
// space_estimate, and the lines `cohex datagen` prints on stderr.
py::dict datagen(const DatagenArgs& a) {
  generator::DatagenOptions o;
  o.config = a.config;
  o.out = a.out;
  o.seed = a.seed;
  o.count = a.count;
  o.exclude_task_types = a.exclude_task_types;
  o.episodes = a.episodes;
  o.seed_episodes = a.seed_episodes;
  o.allow_fewer = a.allow_fewer;
  o.workers = a.workers;
  o.shard = a.shard;
  o.shards = a.shards;
  SignalPoll poll;
  o.poll = [&poll] { poll(); };
  const generator::GenerationReport r = without_gil([&] { return generator::run_datagen(o); });
  py::dict d;
  d["requested"] = r.requested;
  d["generated"] = r.generated;
  d["rejected"] = r.rejected;
  d["warnings"] = r.warnings;
  d["space_estimate"] = r.space_estimate;
  d["summary"] = generator::format_report(r, a.out);
  return d;
}

}  // namespace

void add_datagen(py::module_& m) {
  m.def(
      "datagen",
      [](const std::string& config, const std::string& out, std::optional<uint64_t> seed,
         std::optional<int> count, const std::vector<std::string>& exclude, bool episodes,
         const std::string& seed_episodes, bool allow_fewer, int workers, int shard, int shards) {
        return datagen(DatagenArgs{config, out, seed, count, exclude, episodes, seed_episodes,
                                   allow_fewer, workers, shard, shards});
      },
      py::arg("config"), py::arg("out"), py::arg("seed"), py::arg("count"), py::arg("exclude"),
      py::arg("episodes"), py::arg("seed_episodes"), py::arg("allow_fewer"), py::arg("workers"),
      py::arg("shard"), py::arg("shards"),
      "`cohex datagen`: generates and writes `out` atomically; returns the report.");
  m.def(
      "datagen_space",
      [](const std::string& config) {
        return without_gil(
            [&] { return generator::format_space_json(generator::config_space(config), config); });
      },
      py::arg("config"), "`cohex data stats CONFIG --json`: the distinct space.");
}

}  // namespace cohex::python
