// main() of every cohex test executable: GoogleTest's, behind the fork server that lets CTest
// skip LibTorch's start-up for each test (tests/test_zygote.h).

#include <gtest/gtest.h>

#include "tests/test_zygote.h"

int main(int argc, char** argv) {
  return cohex::testing::zygote_main(argc, argv, [](int n, char** args) {
    ::testing::InitGoogleTest(&n, args);
    return RUN_ALL_TESTS();
  });
}
