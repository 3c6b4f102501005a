#pragma once
// The generator's random numbers: std::mt19937_64 (whose output sequence the C++ standard
// fixes) with our own uniform integer, choice and shuffle, so that a seed gives byte-identical
// data with any standard library (std::uniform_int_distribution and std::shuffle are
// implementation-defined and differ between libstdc++ and libc++).

#include <cstdint>
#include <random>
#include <string>
#include <utility>
#include <vector>

namespace cohex::generator {

/// A seeded random source with portable helpers.
class Rng {
 public:
  explicit Rng(uint64_t seed) : engine_(seed) {}

  /// The next raw 64-bit output.
  uint64_t next() { return engine_(); }

  /// A uniform integer in [0, n) (n > 0), by rejection of the biased top range.
  size_t index(size_t n) {
    const uint64_t range = static_cast<uint64_t>(n);
    const uint64_t limit = UINT64_MAX - UINT64_MAX % range;
    uint64_t x;
    do {
      x = engine_();
    } while (x >= limit);
    return static_cast<size_t>(x % range);
  }

  /// A uniform double in [0, 1) from the top 53 bits.
  double uniform() { return static_cast<double>(engine_() >> 11) * (1.0 / 9007199254740992.0); }

  /// True with probability p.
  bool chance(double p) { return uniform() < p; }

  /// A uniform element of a non-empty vector.
  template <typename T>
  const T& choice(const std::vector<T>& v) {
    return v[index(v.size())];
  }

  /// Fisher–Yates shuffle (from the back, as Knuth's algorithm P).
  template <typename T>
  void shuffle(std::vector<T>* v) {
    for (size_t i = v->size(); i > 1; --i) std::swap((*v)[i - 1], (*v)[index(i)]);
  }

  /// `n` characters drawn uniformly from `alphabet`.
  std::string token(size_t n, const std::string& alphabet) {
    std::string s;
    for (size_t i = 0; i < n; ++i) s += alphabet[index(alphabet.size())];
    return s;
  }

 private:
  std::mt19937_64 engine_;
};

}  // namespace cohex::generator
