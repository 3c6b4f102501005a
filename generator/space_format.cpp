// The distinct-space estimate of a generator config as `cohex data stats` prints it: JSON and the
// text table. The estimate itself is scale.cpp's.

#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <exception>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <thread>
#include <unordered_set>

#include "core/error.h"
#include "core/file_kind.h"
#include "core/file_util.h"
#include "core/labels.h"
#include "data/dataset.h"
#include "data/pairs.h"
#include "generator/plain_space.h"
#include "generator/scale.h"
#include "generator/unobserved_claims.h"

namespace cohex::generator {

std::string format_space_json(const SpaceEstimate& est, const std::string& source) {
  Json rows = Json::array();
  for (const auto& r : est.rows) {
    rows.push_back({{"task", r.task},
                    {"family", r.cell},
                    {"entries", r.entries},
                    {"phrasings", r.phrasings},
                    {"capacity", r.capacity},
                    {"quota", r.quota}});
  }
  Json doc = {{"source", source},
              {"scale", est.scale},
              {"variants", est.variants},
              {"max_count", est.max_count},
              {"rows", rows}};
  return doc.dump(1) + "\n";
}

std::string format_space_text(const SpaceEstimate& est, const std::string& source) {
  std::string s = fmt::format(
      "{}: distinct space{} (plan pairs: {}; _e and _c of a family share theirs) from {} task "
      "variants; counts up to {} fit\n",
      source, est.scale ? "" : " of the plain generator (no \"scale\")",
      est.scale ? "deck entries x phrasings"
                : "the distinct plan pairs of every injection in every phrasing",
      est.variants, est.max_count);
  size_t w = 4;
  for (const auto& r : est.rows) w = std::max(w, r.task.size());
  s += fmt::format("{:<{}}  {:<16} {:>8} {:>9} {:>10} {:>8}\n", "task", w, "family", "entries",
                   "phrasings", "capacity", "quota");
  long long total = 0;
  for (const auto& r : est.rows) {
    s += fmt::format("{:<{}}  {:<16} {:>8} {:>9} {:>10} {:>8}\n", r.task, w, r.cell, r.entries,
                     r.phrasings, r.capacity, r.quota);
    total += r.capacity;
  }
  s += fmt::format("{:<{}}  {:<16} {:>8} {:>9} {:>10}\n", "total", w, "", "", "", total);
  return s;
}

}  // namespace cohex::generator
