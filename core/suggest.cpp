#include "core/suggest.h"

#include <algorithm>
#include <numeric>

#include "core/strings.h"

namespace cohex {

size_t edit_distance(std::string_view a, std::string_view b) {
  // One row of the dynamic-programming table at a time: row[j] is the distance between the
  // first i characters of `a` and the first j of `b`.
  std::vector<size_t> row(b.size() + 1);
  std::iota(row.begin(), row.end(), size_t{0});
  for (size_t i = 1; i <= a.size(); ++i) {
    size_t diagonal = row[0];
    row[0] = i;
    for (size_t j = 1; j <= b.size(); ++j) {
      const size_t substitute = diagonal + (a[i - 1] == b[j - 1] ? 0 : 1);
      diagonal = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, substitute});
    }
  }
  return row[b.size()];
}

std::string closest_match(const std::string& word, const std::vector<std::string>& candidates) {
  const std::string w = lower(word);
  const size_t limit = std::max<size_t>(2, w.size() / 3);
  std::string best;
  size_t best_distance = limit + 1;
  for (const std::string& c : candidates) {
    if (c == word) continue;
    const size_t d = edit_distance(w, lower(c));
    if (d < best_distance && d < w.size()) {
      best = c;
      best_distance = d;
    }
  }
  if (!best.empty() || w.size() < 3) return best;
  std::string prefixed;
  for (const std::string& c : candidates) {
    if (lower(c).compare(0, w.size(), w) != 0 || c == word) continue;
    if (!prefixed.empty()) return "";  // two commands start so: no guess
    prefixed = c;
  }
  return prefixed;
}

std::string did_you_mean(const std::string& word,
                         const std::vector<std::string>& candidates,
                         char quote) {
  const std::string match = closest_match(word, candidates);
  if (match.empty()) return "";
  return std::string("; did you mean ") + quote + match + quote + "?";
}

}  // namespace cohex
