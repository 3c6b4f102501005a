// main() of every cohex test executable: GoogleTest's, behind the fork server that lets CTest
// skip LibTorch's start-up for each test (tests/test_zygote.h).

#include <gtest/gtest.h>

#include <cstdlib>

#include "tests/test_zygote.h"

int main(int argc, char** argv) {
  return cohex::testing::zygote_main(argc, argv, [](int n, char** args) {
    // What `cohex` would set: its model commands re-execute themselves once to set these
    // (cli/main.cpp), so each `cohex` a test runs starts LibTorch once instead of twice (0.6 s
    // each). A value from the environment is kept; Consistency.ModelCommandsSetIdleThreadsToSleep
    // runs `cohex` without them.
    ::setenv("OMP_WAIT_POLICY", "PASSIVE", /*overwrite=*/0);
    ::setenv("OPENBLAS_THREAD_TIMEOUT", "20", /*overwrite=*/0);
    ::testing::InitGoogleTest(&n, args);
    return RUN_ALL_TESTS();
  });
}
