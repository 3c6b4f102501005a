// The test fork server (tests/test_zygote.h): a test run through cohex_test_run gets
// the client's working directory, environment and streams, in a fresh copy of the initialised
// executable each time; its exit status or signal is the client's; a server serves one
// environment; and a test whose client is killed (ctest's timeout) is killed with it.

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <map>
#include <regex>
#include <sstream>
#include <thread>

#include "core/file_util.h"
#include "tests/command.h"
#include "tests/testing.h"

namespace cohex::testing {
namespace {
namespace fs = std::filesystem;

const std::string kClient = std::string(COHEX_BUILD_DIR) + "/cohex_test_run";
const std::string kProbe = std::string(COHEX_BUILD_DIR) + "/cohex_zygote_probe";

// The probe's `key=value` lines.
std::map<std::string, std::string> report(const std::string& output) {
  std::map<std::string, std::string> r;
  std::istringstream in(output);
  for (std::string line; std::getline(in, line);) {
    const auto eq = line.find('=');
    if (eq != std::string::npos) r[line.substr(0, eq)] = line.substr(eq + 1);
  }
  return r;
}

CommandResult probe(const std::string& test, const std::string& env, const fs::path& cwd) {
  return run_command("cd " + shell_quote(cwd.string()) + " && env " + env + " " +
                     shell_quote(kClient) + " " + shell_quote(kProbe) + " --gtest_filter=Probe." +
                     test);
}

TEST(TestZygote, RunsEachTestInAForkedCopyWithTheClientsDirectoryAndEnvironment) {
  const fs::path dir = make_temp_dir("zygote");
  // A value of this process's own, so that no earlier run's server has this environment.
  const std::string tag = std::to_string(::getpid());
  auto a = probe("Reports", "PROBE_VALUE=one-" + tag, dir);
  ASSERT_EQ(a.exit_code, 0) << a.output;
  auto b = probe("Reports", "PROBE_VALUE=one-" + tag, fs::temp_directory_path());
  ASSERT_EQ(b.exit_code, 0) << b.output;
  auto c = probe("Reports", "PROBE_VALUE=two-" + tag, dir);
  ASSERT_EQ(c.exit_code, 0) << c.output;
  const auto ra = report(a.output), rb = report(b.output), rc = report(c.output);
  EXPECT_EQ(ra.at("cwd"), fs::canonical(dir).string());
  EXPECT_EQ(rb.at("cwd"), fs::canonical(fs::temp_directory_path()).string());
  EXPECT_EQ(ra.at("value"), "one-" + tag);
  EXPECT_EQ(rc.at("value"), "two-" + tag);
  // Forked: initialised in another process (the server), the same one for a and b ...
  EXPECT_NE(ra.at("initialised_in"), ra.at("pid"));
  EXPECT_EQ(ra.at("initialised_in"), rb.at("initialised_in"));
  // ... each test a fresh copy of it (its statics as initialised) ...
  EXPECT_EQ(ra.at("runs"), "1");
  EXPECT_EQ(rb.at("runs"), "1");
  // ... and another environment is another server.
  EXPECT_NE(rc.at("initialised_in"), ra.at("initialised_in"));

  // Off: the probe runs in the client's own process tree, initialised where it runs.
  auto d = probe("Reports", "COHEX_TEST_ZYGOTE=off PROBE_VALUE=one-" + tag, dir);
  ASSERT_EQ(d.exit_code, 0) << d.output;
  EXPECT_EQ(report(d.output).at("initialised_in"), report(d.output).at("pid"));
}

TEST(TestZygote, TheClientEndsAsTheTestEnded) {
  const fs::path dir = make_temp_dir("zygote");
  auto failed = probe("Fails", "", dir);
  EXPECT_EQ(failed.exit_code, 1) << failed.output;
  EXPECT_NE(failed.output.find("failed on purpose"), std::string::npos) << failed.output;
  // A signal: the client raises it on itself, so that CTest reports it as for the test.
  const std::string cmd = "cd " + shell_quote(dir.string()) + " && " + shell_quote(kClient) + " " +
                          shell_quote(kProbe) + " --gtest_filter=Probe.Aborts 2>/dev/null";
  const int status = std::system(cmd.c_str());
  // /bin/sh reports a child killed by signal n as 128 + n.
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 128 + SIGABRT);
}

// A probe test (`Probe.<name>`, which writes its pid to $PROBE_PID_FILE) started through the
// client in a child process, and the pid the test wrote (0 if it never started).
struct StartedProbe {
  pid_t client = 0;
  pid_t test = 0;
};

StartedProbe start_probe(const std::string& name, const fs::path& pid_file) {
  StartedProbe p;
  p.client = ::fork();
  if (p.client == 0) {
    ::setenv("PROBE_PID_FILE", pid_file.c_str(), 1);
    const std::string filter = "--gtest_filter=Probe." + name;
    ::execl(kClient.c_str(), kClient.c_str(), kProbe.c_str(), filter.c_str(),
            static_cast<char*>(nullptr));
    ::_exit(127);
  }
  for (int i = 0; i < 600 && p.test == 0; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    if (fs::exists(pid_file)) p.test = std::atoi(read_file(pid_file).c_str());
  }
  return p;
}

TEST(TestZygote, AKilledClientTakesItsTestWithIt) {
  const fs::path dir = make_temp_dir("zygote");
  const auto [client, test] = start_probe("Sleeps", dir / "pid");
  ASSERT_GT(test, 0) << "the test never started";
  ASSERT_EQ(::kill(test, 0), 0);
  ::kill(client, SIGKILL);
  ::waitpid(client, nullptr, 0);
  bool gone = false;
  for (int i = 0; i < 100 && !gone; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    gone = ::kill(test, 0) != 0;
  }
  EXPECT_TRUE(gone) << "test process " << test << " outlived its client";
}

// SIGTERM to the client reaches the test process, which handles it (here: ends passing), as
// it would running in the client's place; without the hand-on the client would die by the
// signal and its test by the server's SIGKILL.
TEST(TestZygote, ASignalledClientPassesTheSignalOn) {
  const fs::path dir = make_temp_dir("zygote-signal");
  const auto [client, test] = start_probe("EndsOnSigterm", dir / "pid");
  ASSERT_GT(test, 0) << "the test never started";
  ASSERT_NE(test, client) << "the probe ran in the client's place, not through the server";
  ::kill(client, SIGTERM);
  int status = 0;
  ::waitpid(client, &status, 0);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "status " << status;
  EXPECT_TRUE(fs::exists(dir / "pid.term"));
}

// The command line through its fork server (testing::cohex_program) is the binary: the same
// output and exit status for help, a version, bad input and a command that writes a file, with
// COHEX_* variables read per command (a fault at point 1 fails the write, point 0 lists).
TEST(CohexZygote, CommandsPrintAndExitAsTheBinaryDoes) {
  if (cohex_program() == COHEX_BINARY) GTEST_SKIP() << "built without the fork server";
  const fs::path dir = make_temp_dir("cohex-zygote");
  const std::string out = shell_quote((dir / "stats.json").string());
  const std::string split = shell_quote((coexp_dir() / "preprocessed" / "val.csv").string());
  for (const std::string& args :
       {std::string("--version"), std::string("split --help"), std::string("bench --help"),
        std::string("predict --no-such-flag"), std::string("data stats --json " + split),
        std::string("data stats /no/such/file"), "rules --data " + split + " --out " + out,
        "COHEX_FAULT_INJECT=1:EIO rules --data " + split + " --out " + out}) {
    SCOPED_TRACE(args);
    const size_t env = args.rfind("COHEX_", 0) == 0 ? args.find(' ') + 1 : 0;
    const std::string prefix = args.substr(0, env), rest = args.substr(env);
    const CommandResult direct = run_command(prefix + shell_quote(COHEX_BINARY) + " " + rest);
    const CommandResult forked = run_command(prefix + shell_quote(cohex_program()) + " " + rest);
    EXPECT_EQ(forked.exit_code, direct.exit_code);
    // Temporary names carry the process id.
    const std::regex pid("\\.tmp-[0-9]+-[0-9]+");
    EXPECT_EQ(std::regex_replace(forked.output, pid, ".tmp"),
              std::regex_replace(direct.output, pid, ".tmp"));
  }
}

}  // namespace
}  // namespace cohex::testing
