// testing::make_temp_dir's folders are removed when the test process's tests end (tests/testing.h),
// both when a test runs in a process of its own and in a fork of the test server
// (tests/test_zygote.h), whose child ends with _exit; a folder a test made unwritable goes too;
// and fuzz_replay leaves no scratch folder.

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <string>

#include "core/file_util.h"
#include "tests/command.h"
#include "tests/testing.h"

namespace cohex::testing {
namespace {
namespace fs = std::filesystem;

const std::string kTempDirsSelf = std::string(COHEX_BUILD_DIR) + "/tests_integration_tests";
const std::string kTempDirsClient = std::string(COHEX_BUILD_DIR) + "/cohex_test_run";

// Run by the test below in a child process: makes a folder with a file and an unwritable
// subfolder, and tells the parent where (COHEX_TEMP_DIR_PROBE names the file to write).
TEST(TempDirs, OneMadeForATestIsThereDuringTheTest) {
  const fs::path dir = make_temp_dir("probe");
  write_file_atomic(dir / "file.txt", "x");
  fs::create_directory(dir / "locked");
  write_file_atomic(dir / "locked" / "inside.txt", "y");
  fs::permissions(dir / "locked", fs::perms::owner_read | fs::perms::owner_exec);
  EXPECT_TRUE(fs::is_regular_file(dir / "locked" / "inside.txt"));
  if (const char* out = std::getenv("COHEX_TEMP_DIR_PROBE")) write_file_atomic(out, dir.string());
}

TEST(TempDirs, AreRemovedWhenTheTestProcessEnds) {
  for (const bool through_server : {false, true}) {
    SCOPED_TRACE(through_server ? "through the test server" : "in a process of its own");
    const fs::path record = make_temp_dir("probe-record") / "path.txt";
    const std::string runner = through_server ? shell_quote(kTempDirsClient) + " " : "";
    const auto r = run_command("COHEX_TEMP_DIR_PROBE=" + shell_quote(record.string()) +
                               (through_server ? "" : " COHEX_TEST_ZYGOTE=off") + " " + runner +
                               shell_quote(kTempDirsSelf) +
                               " --gtest_filter=TempDirs.OneMadeForATestIsThereDuringTheTest");
    ASSERT_EQ(r.exit_code, 0) << r.output;
    const fs::path made = read_file(record);
    ASSERT_EQ(made.filename().string().rfind("cohex-probe-", 0), 0u) << made;
    EXPECT_FALSE(fs::exists(made)) << made << " outlived its test";
  }
}

// fuzz_replay's scratch folder (fuzz/fuzz_util.h) goes too: it used to be removed only by a static
// destructor, which the test server's _exit skips.
TEST(TempDirs, FuzzReplayLeavesNoScratchFolder) {
  const fs::path tmp = make_temp_dir("replay-tmpdir");
  const auto r =
      run_command("TMPDIR=" + shell_quote(tmp.string()) + " " + shell_quote(kTempDirsClient) + " " +
                  shell_quote(std::string(COHEX_BUILD_DIR) + "/fuzz/fuzz_replay") + " pairs_tsv " +
                  shell_quote(std::string(COHEX_SOURCE_DIR) + "/fuzz/corpus/pairs_tsv"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(fs::is_empty(tmp)) << fs::directory_iterator(tmp)->path();
}

}  // namespace
}  // namespace cohex::testing
