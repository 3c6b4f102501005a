#pragma once
// numpy's legacy random generator (`numpy.random.RandomState`), reproduced draw for draw so that
// the authors' scikit-learn split (make_splits.py: random_state=0) can be rebuilt in C++.

#include <cstdint>
#include <random>
#include <utility>
#include <vector>

namespace cohex::data {

/// numpy's legacy `RandomState(seed)`, limited to the calls scikit-learn's splitters make.
///
/// The bit generator is MT19937 seeded by init_genrand, which is exactly `std::mt19937(seed)`:
/// RandomState(0)'s raw 32-bit stream starts 2357136044, 2546248239, 3071714933. Bounded
/// integers use numpy's `random_interval` (numpy/random/src/distributions/distributions.c):
/// mask a raw draw to the smallest all-ones mask covering `max` and reject values above `max`.
/// Shuffles are numpy's Fisher–Yates from the last index down (mtrand.pyx, `_shuffle_raw`).
/// Not thread-safe; one instance per sequence of draws, as in numpy.
class RandomState {
 public:
  /// RandomState(seed) for an integer seed in [0, 2^32) (numpy's `_legacy_seeding`).
  explicit RandomState(uint32_t seed);

  /// The next raw 32-bit MT19937 output (numpy's `next_uint32`).
  uint32_t next_uint32();

  /// Two raw draws, high word first (numpy's legacy `next_uint64` for MT19937).
  uint64_t next_uint64();

  /// A uniform integer in [0, max] by masked rejection (numpy's `random_interval`). max = 0
  /// consumes no draw; max < 2^32 consumes 32-bit draws, larger max 64-bit draws.
  uint64_t random_interval(uint64_t max);

  /// `shuffle(x)` for a 1-d array: for i = n-1 down to 1, swap x[i] with x[random_interval(i)].
  template <typename T>
  void shuffle(std::vector<T>* values) {
    for (size_t i = values->size(); i-- > 1;) {
      size_t j = static_cast<size_t>(random_interval(i));
      using std::swap;
      swap((*values)[i], (*values)[j]);
    }
  }

  /// `permutation(n)`: arange(n), shuffled.
  std::vector<int64_t> permutation(int64_t n);

  /// `permutation(x)` for a 1-d array: a shuffled copy (same draws as shuffling `x` itself).
  template <typename T>
  std::vector<T> permutation(std::vector<T> values) {
    shuffle(&values);
    return values;
  }

  /// `choice(n, size, replace=False)` without probabilities: legacy RandomState takes
  /// `permutation(n)[:size]` (mtrand.pyx), so it consumes n-1 interval draws even when
  /// size == n. Requires 0 <= size <= n.
  std::vector<int64_t> choice_without_replacement(int64_t n, int64_t size);

 private:
  std::mt19937 mt_;
};

}  // namespace cohex::data
