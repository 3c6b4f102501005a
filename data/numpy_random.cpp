#include "data/numpy_random.h"

#include <numeric>
#include <stdexcept>

namespace cohex::data {

RandomState::RandomState(uint32_t seed) : mt_(seed) {}

uint32_t RandomState::next_uint32() { return static_cast<uint32_t>(mt_()); }

uint64_t RandomState::next_uint64() {
  uint64_t high = next_uint32();
  uint64_t low = next_uint32();
  return (high << 32) | low;
}

uint64_t RandomState::random_interval(uint64_t max) {
  if (max == 0) return 0;
  // Smallest all-ones mask >= max.
  uint64_t mask = max;
  mask |= mask >> 1;
  mask |= mask >> 2;
  mask |= mask >> 4;
  mask |= mask >> 8;
  mask |= mask >> 16;
  mask |= mask >> 32;
  uint64_t value;
  if (max <= 0xffffffffULL) {
    while ((value = (next_uint32() & mask)) > max) {
    }
  } else {
    while ((value = (next_uint64() & mask)) > max) {
    }
  }
  return value;
}

std::vector<int64_t> RandomState::permutation(int64_t n) {
  if (n < 0) throw std::invalid_argument("RandomState::permutation: negative size");
  std::vector<int64_t> values(static_cast<size_t>(n));
  std::iota(values.begin(), values.end(), int64_t{0});
  shuffle(&values);
  return values;
}

std::vector<int64_t> RandomState::choice_without_replacement(int64_t n, int64_t size) {
  if (size < 0 || size > n) {
    throw std::invalid_argument("RandomState::choice_without_replacement: size out of range");
  }
  std::vector<int64_t> perm = permutation(n);
  perm.resize(static_cast<size_t>(size));
  return perm;
}

}  // namespace cohex::data
