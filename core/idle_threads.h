#pragma once
// How LibTorch's two thread pools wait when idle, as cohex's model commands run them
// (cli/main.cpp; docs/performance.md, Thread pools): libgomp's idle threads sleep rather than
// spin, and OpenBLAS's poll for 2^20 cycles (well under a millisecond) instead of 2^28. Both
// libraries read their variable once, when they are loaded, so a value must be in a process's
// environment before it starts. Header-only: the tests' fork-server client uses it too.

#include <cstdlib>

namespace cohex {

inline constexpr const char* kOmpWaitPolicy = "PASSIVE";     // OMP_WAIT_POLICY
inline constexpr const char* kOpenBlasThreadTimeout = "20";  // OPENBLAS_THREAD_TIMEOUT

/// Sets OMP_WAIT_POLICY and OPENBLAS_THREAD_TIMEOUT in this process's environment where they
/// are unset, for the processes it starts; a value already there is kept.
inline void set_idle_thread_defaults() {
  ::setenv("OMP_WAIT_POLICY", kOmpWaitPolicy, /*overwrite=*/0);
  ::setenv("OPENBLAS_THREAD_TIMEOUT", kOpenBlasThreadTimeout, /*overwrite=*/0);
}

}  // namespace cohex
