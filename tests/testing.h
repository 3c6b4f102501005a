#pragma once
// Helpers shared by cohex's tests: locating ../shared, running the cohex binary, temp folders.

#include <filesystem>
#include <string>

#include "core/error.h"

namespace cohex::testing {

/// ../shared/fixtures/hf-tiny (or $COHEX_FIXTURES_DIR). Fails the calling test (ADD_FAILURE +
/// exception) when absent: golden tests must never pass by skipping.
std::filesystem::path fixtures_dir();

/// The authors' coexp data (find_coexp_dir()); fails the test when absent.
std::filesystem::path coexp_dir();

/// The source tree (for configs/).
std::filesystem::path source_dir();

/// A fresh empty folder under the system temp dir, removed with everything in it when the
/// process's tests end, unless one failed or COHEX_KEEP_TEST_DIRS is set.
std::filesystem::path make_temp_dir(const std::string& prefix);

/// Result of running the cohex binary.
struct CommandResult {
  int exit_code = -1;  // the process exit status (-1 if it did not exit normally)
  std::string output;  // stdout and stderr together
};

/// Runs `cohex <args>` (args is shell-quoted by the caller) and captures its output.
CommandResult run_cohex(const std::string& args);

/// The program a test runs as `cohex`, unquoted: with the fork server built
/// (COHEX_TEST_ZYGOTE), its client cohex_test_cli, which runs the command line in a fork of an
/// initialised process (tests/cohex_zygote.cpp) instead of paying LibTorch's start-up again;
/// otherwise the cohex binary. Tests that signal, time or inspect the cohex process itself use
/// COHEX_BINARY.
std::string cohex_program();

/// The message of the UserError `f()` throws; "" when it throws none (any other exception
/// propagates, failing the test).
template <typename F>
std::string user_error_of(F&& f) {
  try {
    f();
  } catch (const UserError& e) {
    return e.what();
  }
  return "";
}

/// Quotes a string for /bin/sh.
std::string shell_quote(const std::string& s);

/// How often `needle` (not empty) occurs in `text`, overlapping occurrences counted.
int count_of(const std::string& text, const std::string& needle);

}  // namespace cohex::testing
