// A test executable for tests/test_zygote_integration_test.cpp (not run by CTest itself): its
// tests say where and in which process they ran, so that the test can tell a forked child
// from a fresh process and check what the child was given.

#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <thread>

namespace {

// Set during static initialisation: the server's pid in a forked child, the test's own in a
// fresh process.
const pid_t kInitialisedIn = ::getpid();
int runs = 0;

TEST(Probe, Reports) {
  char cwd[4096];
  ASSERT_NE(::getcwd(cwd, sizeof cwd), nullptr);
  const char* value = std::getenv("PROBE_VALUE");
  std::printf("cwd=%s\nvalue=%s\ninitialised_in=%d\npid=%d\nruns=%d\n", cwd, value ? value : "",
              static_cast<int>(kInitialisedIn), static_cast<int>(::getpid()), ++runs);
  std::fflush(stdout);
}

TEST(Probe, Fails) { ADD_FAILURE() << "failed on purpose"; }

TEST(Probe, Aborts) { std::abort(); }

// Writes its pid to $PROBE_PID_FILE, then sleeps (to be killed with its client).
TEST(Probe, Sleeps) {
  std::ofstream(std::getenv("PROBE_PID_FILE")) << ::getpid() << "\n";
  std::this_thread::sleep_for(std::chrono::seconds(60));
}

// Writes its pid to $PROBE_PID_FILE, then waits for SIGTERM and ends the test passing, having
// written "terminated" to $PROBE_PID_FILE.term.
volatile sig_atomic_t terminated = 0;
TEST(Probe, EndsOnSigterm) {
  ::signal(SIGTERM, [](int) { terminated = 1; });
  std::ofstream(std::getenv("PROBE_PID_FILE")) << ::getpid() << "\n";
  for (int i = 0; i < 600 && !terminated; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  ASSERT_TRUE(terminated);
  std::ofstream(std::string(std::getenv("PROBE_PID_FILE")) + ".term") << "terminated\n";
}

}  // namespace
