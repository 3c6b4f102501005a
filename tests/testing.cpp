#include "tests/testing.h"

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <system_error>
#include <vector>

#include "core/paths.h"
#include "tests/command.h"

#ifndef COHEX_SOURCE_DIR
#error "COHEX_SOURCE_DIR must be defined"
#endif

namespace cohex::testing {
namespace fs = std::filesystem;

fs::path source_dir() { return fs::path(COHEX_SOURCE_DIR); }

fs::path fixtures_dir() {
  fs::path dir;
  if (const char* env = std::getenv("COHEX_FIXTURES_DIR"); env && *env) {
    dir = env;
  } else {
    dir = source_dir() / "../shared/fixtures/hf-tiny";
  }
  if (!fs::exists(dir / "deberta-v3-tiny.golden.json")) {
    ADD_FAILURE() << "golden fixtures not found at " << dir
                  << " (set COHEX_FIXTURES_DIR or place ../shared beside the checkout)";
    throw std::runtime_error("fixtures missing");
  }
  return fs::weakly_canonical(dir);
}

fs::path coexp_dir() {
  auto dir = find_coexp_dir();
  if (!dir) {
    ADD_FAILURE() << "the authors' coexp data was not found (COHEX_COEXP_DIR, data/coexp, "
                     "../shared/coexp); scripts/find_data.sh fetches it or says where it goes";
    throw std::runtime_error("coexp data missing");
  }
  return *dir;
}

namespace {

// The folders make_temp_dir made in this process. Before, nothing removed them: every ctest run
// left ~500 folders in /tmp (2062 of them, 3.6 GB, on one machine after a few days).
std::vector<fs::path>& made_dirs() {
  static std::vector<fs::path> dirs;
  return dirs;
}

// Removes them when the process's tests are done: a GoogleTest environment's TearDown runs at the
// end of RUN_ALL_TESTS, so also in a fork of the test server (tests/test_zygote.h), which ends with
// _exit and runs no atexit handler. Kept when a test failed (to look at) or with
// COHEX_KEEP_TEST_DIRS set.
class TempDirCleanup : public ::testing::Environment {
 public:
  void TearDown() override {
    if (std::getenv("COHEX_KEEP_TEST_DIRS") != nullptr) return;
    if (::testing::UnitTest::GetInstance()->failed_test_count() > 0) return;
    for (const fs::path& dir : made_dirs()) {
      std::error_code ec;
      fs::remove_all(dir, ec);
      if (!ec) continue;
      // A test that took write permission away from a folder (checkpoint errors do): give it
      // back everywhere below, then remove again.
      for (auto it = fs::recursive_directory_iterator(dir, ec);
           !ec && it != fs::recursive_directory_iterator(); it.increment(ec)) {
        fs::permissions(it->path(), fs::perms::owner_all, fs::perm_options::add, ec);
      }
      fs::remove_all(dir, ec);
    }
    made_dirs().clear();
  }
};

[[maybe_unused]] const bool kCleanupRegistered =
    (::testing::AddGlobalTestEnvironment(new TempDirCleanup), true);

}  // namespace

fs::path make_temp_dir(const std::string& prefix) {
  std::string templ = (fs::temp_directory_path() / ("cohex-" + prefix + "-XXXXXX")).string();
  if (!::mkdtemp(templ.data())) throw std::runtime_error("mkdtemp failed");
  made_dirs().push_back(templ);
  return templ;
}

int count_of(const std::string& text, const std::string& needle) {
  int n = 0;
  for (size_t at = text.find(needle); at != std::string::npos; at = text.find(needle, at + 1)) ++n;
  return n;
}

std::string shell_quote(const std::string& s) {
  std::string out = "'";
  for (char c : s) {
    if (c == '\'') {
      out += "'\\''";
    } else {
      out += c;
    }
  }
  return out + "'";
}

std::string cohex_program() {
#ifdef COHEX_TEST_CLI
  return COHEX_TEST_CLI;
#else
  return COHEX_BINARY;
#endif
}

CommandResult run_cohex(const std::string& args) {
  return run_command(shell_quote(cohex_program()) + " " + args);
}

CommandResult run_command(const std::string& command) {
  const std::string cmd = command + " 2>&1";
  CommandResult result;
  FILE* pipe = ::popen(cmd.c_str(), "r");
  if (!pipe) throw std::runtime_error("popen failed");
  std::array<char, 4096> buf;
  size_t n;
  while ((n = std::fread(buf.data(), 1, buf.size(), pipe)) > 0) result.output.append(buf.data(), n);
  int status = ::pclose(pipe);
  if (WIFEXITED(status)) result.exit_code = WEXITSTATUS(status);
  return result;
}

}  // namespace cohex::testing
