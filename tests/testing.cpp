#include "tests/testing.h"

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>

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
                     "../shared/coexp)";
    throw std::runtime_error("coexp data missing");
  }
  return *dir;
}

fs::path make_temp_dir(const std::string& prefix) {
  std::string templ = (fs::temp_directory_path() / ("cohex-" + prefix + "-XXXXXX")).string();
  if (!::mkdtemp(templ.data())) throw std::runtime_error("mkdtemp failed");
  return templ;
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

CommandResult run_cohex(const std::string& args) {
  return run_command(shell_quote(COHEX_BINARY) + " " + args);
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
