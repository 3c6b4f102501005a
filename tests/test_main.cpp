// main() of every cohex test executable: GoogleTest's, behind the fork server that lets CTest
// skip LibTorch's start-up for each test (tests/test_zygote.h).

#include <gtest/gtest.h>

#include "core/idle_threads.h"
#include "tests/test_zygote.h"

int main(int argc, char** argv) {
  return cohex::testing::zygote_main(argc, argv, [](int n, char** args) {
    // What `cohex` would set: its model commands re-execute themselves once to set these
    // (cli/main.cpp), so each `cohex` a test runs starts LibTorch once instead of twice (0.6 s
    // each). A value from the environment is kept; Consistency.ModelCommandsSetIdleThreadsToSleep
    // runs `cohex` without them.
    cohex::set_idle_thread_defaults();
    ::testing::InitGoogleTest(&n, args);
    return RUN_ALL_TESTS();
  });
}
