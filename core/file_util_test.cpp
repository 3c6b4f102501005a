// Crash-safe output: files and folders appear whole or not at all, and what a killed run left
// behind is cleaned up by the next.

#include "core/file_util.h"

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <stdexcept>
#include <string>

#include "core/error.h"
#include "tests/testing.h"

namespace cohex {
namespace {
namespace fs = std::filesystem;

int entries(const fs::path& dir) {
  int n = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir)) ++n;
  return n;
}

TEST(FileUtil, WriteFileAtomicReplacesTheFileAndLeavesNoTemporary) {
  const fs::path dir = testing::make_temp_dir("file-util");
  write_file_atomic(dir / "a.txt", "old");
  write_file_atomic(dir / "a.txt", "new");
  EXPECT_EQ(read_file(dir / "a.txt"), "new");
  EXPECT_EQ(entries(dir), 1);
}

TEST(FileUtil, AFailedFillLeavesTheOldFolderAndNoTemporary) {
  const fs::path dir = testing::make_temp_dir("file-util");
  const fs::path out = dir / "out";
  write_dir_atomic(out, [](const fs::path& tmp) { write_file_atomic(tmp / "x", "1"); });
  EXPECT_THROW(write_dir_atomic(out,
                                [](const fs::path& tmp) {
                                  write_file_atomic(tmp / "x", "2");
                                  throw std::runtime_error("fill failed");
                                }),
               std::runtime_error);
  EXPECT_EQ(read_file(out / "x"), "1");
  EXPECT_EQ(entries(dir), 1);
  write_dir_atomic(out, [](const fs::path& tmp) { write_file_atomic(tmp / "y", "3"); });
  EXPECT_FALSE(fs::exists(out / "x"));  // replaced as a whole
  EXPECT_EQ(read_file(out / "y"), "3");
}

// `--out explained/` (the docs' own spelling) names the folder, not something inside it.
TEST(FileUtil, AFolderNamedWithATrailingSlashIsBuiltBesideIt) {
  const fs::path dir = testing::make_temp_dir("file-util");
  const std::string out = (dir / "explained").string() + "/";
  write_dir_atomic(out, [](const fs::path& tmp) { write_file_atomic(tmp / "x", "1"); });
  EXPECT_EQ(read_file(dir / "explained" / "x"), "1");
  write_dir_atomic(out, [](const fs::path& tmp) { write_file_atomic(tmp / "x", "2"); });
  EXPECT_EQ(read_file(dir / "explained" / "x"), "2");
  EXPECT_EQ(entries(dir), 1);
  EXPECT_EQ(entries(dir / "explained"), 1);
  EXPECT_EQ(temp_sibling(out).parent_path(), dir);
}

TEST(FileUtil, ReadingAFolderSaysItIsAFolder) {
  const fs::path dir = testing::make_temp_dir("file-util");
  try {
    read_file(dir);
    FAIL() << "expected UserError";
  } catch (const UserError& e) {
    EXPECT_NE(std::string(e.what()).find("is a directory, expected a file"), std::string::npos)
        << e.what();
  }
}

TEST(FileUtil, TemporariesOfDeadProcessesAreRemovedAndLiveOnesKept) {
  const fs::path dir = testing::make_temp_dir("file-util");
  // A pid that certainly existed and is gone: a child that has exited and been reaped.
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) _exit(0);
  ASSERT_EQ(waitpid(child, nullptr, 0), child);
  const std::string dead = ".out.tmp-" + std::to_string(child) + "-0";
  const std::string live = ".out.tmp-" + std::to_string(getppid()) + "-3";  // our parent
  const std::string other = ".other.tmp-" + std::to_string(child) + "-0";   // not out's
  const std::string odd = ".out.tmp-x1-0";                                  // not our naming
  for (const auto& name : {dead, live, other, odd}) {
    fs::create_directories(dir / name / "sub");
  }
  write_dir_atomic(dir / "out", [](const fs::path& tmp) { write_file_atomic(tmp / "f", "ok"); });
  EXPECT_FALSE(fs::exists(dir / dead));
  EXPECT_TRUE(fs::exists(dir / live));
  EXPECT_TRUE(fs::exists(dir / other));
  EXPECT_TRUE(fs::exists(dir / odd));
  EXPECT_EQ(read_file(dir / "out" / "f"), "ok");
}

TEST(FileUtil, DisplayPathJoinsWithOneSeparator) {
  EXPECT_EQ(display_path("out/", "report.md"), "out/report.md");
  EXPECT_EQ(display_path("out", "report.md"), "out/report.md");
  EXPECT_EQ(display_path("out//", "report.md"), "out/report.md");
  EXPECT_EQ(display_path("./out/./", "report.md"), "out/report.md");
  EXPECT_EQ(display_path("/tmp/out/"), "/tmp/out");
  EXPECT_EQ(display_path("/"), "/");
}

}  // namespace
}  // namespace cohex
