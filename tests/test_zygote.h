#pragma once
// A fork server for test executables. A process linked against Debian's LibTorch
// spends about 0.6 s before main() (libtorch_cpu's static initialisers register thousands of
// operators; the dynamic loader binds ~140,000 symbols), and CTest runs every GoogleTest test
// in a process of its own: that start-up, not the tests, was most of `ctest -L unit`. So CTest
// runs each test through `cohex_test_run` (the executables' CROSSCOMPILING_EMULATOR, which
// gtest_discover_tests honours), which asks a server — the same test executable, started once,
// initialised once, waiting before gtest — to fork a child that runs the test, with the
// client's arguments, environment, working directory and standard streams. The child is a
// copy of a process that has done nothing but its static initialisation, as a fresh process
// would have; its exit status (or signal) becomes the client's. It ends with _exit once its
// streams are flushed, skipping static destructors (LibTorch's take 0.3 s; cohex registers
// nothing to run at exit), so a defect that shows only in static destruction is seen by direct
// runs alone (COHEX_TEST_ZYGOTE=off or -DCOHEX_TEST_ZYGOTE=OFF). Android's zygote and Chromium's
// zygote do the same for the same reason.
//
// The protocol, on an abstract Unix socket (no file to go stale; only the same user may
// connect, SO_PEERCRED):
//   client -> server: u64 length, then the request (cwd, argv, environ: u32 count of strings
//                     after cwd, each u32 length + bytes); fds 0, 1, 2 ride the first byte
//                     (SCM_RIGHTS)
//   server -> client: one byte once the test process is forked, its i32 pid, then its i32
//                     wait status once it has ended
// The client passes on to the test process the termination and user signals it gets
// (SIGTERM, SIGINT, SIGHUP, SIGQUIT, SIGUSR1, SIGUSR2), so that signalling the client, as a
// shell's `kill` or `timeout` does, signals the test as if it ran in the client's place.
// A server serves one executable (identified by path, inode, size and mtime) for one
// environment, so a rebuilt executable or another environment gets a server of its own; it
// exits after kIdleSeconds without a request. The server forks a keeper per request, which
// forks the test process (its own process group) and kills that group if the client goes away
// (ctest's timeout), so nothing outlives its test.

#include <functional>
#include <string>

namespace cohex::testing {

/// The variable that turns a test executable into a server for the socket it names.
inline constexpr const char* kZygoteVariable = "COHEX_TEST_ZYGOTE";

/// How long a server waits for its next request before it exits.
inline constexpr int kIdleSeconds = 30;

/// The test executable's main: with kZygoteVariable set, serves requests (each forked child
/// returns here into `run` with the request's argv); otherwise `run(argc, argv)`.
int zygote_main(int argc, char** argv, const std::function<int(int, char**)>& run);

}  // namespace cohex::testing
