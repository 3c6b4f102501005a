// With COHEX_FAULT_INJECT, each operation of write_file_atomic and
// write_dir_atomic in turn fails as a full or failing disk would; after every one the caller
// gets a UserError naming the file and the system's reason, the previous output is intact (or,
// past the rename, the new one is whole), and no temporary is left behind.

#include "core/fault_injection.h"

#include <gtest/gtest.h>
#include <signal.h>
#include <stdlib.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstring>
#include <map>
#include <string>

#include "core/error.h"
#include "core/file_util.h"
#include "tests/testing.h"

namespace cohex {
namespace {
namespace fs = std::filesystem;

// Sets COHEX_FAULT_INJECT for one test and clears it afterwards, so that no other test of this
// executable sees a fault.
class FaultInjection : public ::testing::Test {
 protected:
  void TearDown() override { inject(""); }
  static void inject(const std::string& value) {
    if (value.empty()) {
      ::unsetenv("COHEX_FAULT_INJECT");
    } else {
      ::setenv("COHEX_FAULT_INJECT", value.c_str(), 1);
    }
    reload_fault_injection();
  }
};

// Every file under `dir` (relative path -> content).
std::map<std::string, std::string> snapshot(const fs::path& dir) {
  std::map<std::string, std::string> files;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (e.is_regular_file()) files[fs::relative(e.path(), dir).string()] = read_file(e.path());
  }
  return files;
}

// Names under `dir` that look like a cohex temporary.
std::vector<std::string> temporaries(const fs::path& dir) {
  std::vector<std::string> found;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    if (name.find(".tmp-") != std::string::npos) found.push_back(name);
  }
  return found;
}

TEST_F(FaultInjection, EveryStepOfAFileWriteFailsCleanly) {
  const fs::path dir = testing::make_temp_dir("fault-file");
  const fs::path file = dir / "out.json";
  write_file_atomic(file, "old");
  // open, write, fsync (file), rename, fsync (folder): five points.
  for (int n = 1; n <= 5; ++n) {
    SCOPED_TRACE(n);
    inject(std::to_string(n) + (n % 2 ? ":ENOSPC" : ":EIO"));
    const std::string error = testing::user_error_of([&] { write_file_atomic(file, "new"); });
    EXPECT_NE(error.find(file.string()), std::string::npos) << error;
    EXPECT_NE(error.find(std::strerror(n % 2 ? ENOSPC : EIO)), std::string::npos) << error;
    // Before the rename the old file stays; the failed folder sync comes after it.
    EXPECT_EQ(read_file(file), n < 5 ? "old" : "new");
    EXPECT_TRUE(temporaries(dir).empty());
    write_file_atomic(file, "old");  // the count has passed n: this write succeeds
  }
  inject("6");
  write_file_atomic(file, "new");  // five points only: the sixth is never reached
  EXPECT_EQ(read_file(file), "new");
}

TEST_F(FaultInjection, EveryStepOfAFolderWriteKeepsTheOldFolderOrTheWholeNewOne) {
  const fs::path parent = testing::make_temp_dir("fault-dir");
  const fs::path dir = parent / "checkpoint";
  auto fill = [](const std::string& tag) {
    return [tag](const fs::path& tmp) {
      write_file_atomic(tmp / "a.txt", tag + "-a");
      write_file_atomic(tmp / "sub" / "b.txt", tag + "-b");
    };
  };
  write_dir_atomic(dir, fill("old"));
  const auto old_files = snapshot(dir);
  // mkdir, 2 x 5 file points, rename aside, rename into place, fsync (parent): 14 points.
  int failures = 0;
  for (int n = 1;; ++n) {
    SCOPED_TRACE(n);
    inject(std::to_string(n));
    bool failed = false;
    try {
      write_dir_atomic(dir, fill("new"));
    } catch (const UserError& e) {
      failed = true;
      EXPECT_NE(std::string(e.what()).find(std::strerror(ENOSPC)), std::string::npos) << e.what();
    }
    if (!failed) break;
    ++failures;
    const auto now = snapshot(dir);
    if (n < 14) {
      EXPECT_EQ(now, old_files);
    } else {
      EXPECT_EQ(now.at("a.txt"), "new-a");
      EXPECT_EQ(now.at("sub/b.txt"), "new-b");
    }
    EXPECT_TRUE(temporaries(parent).empty());
    inject("");
    write_dir_atomic(dir, fill("old"));
  }
  EXPECT_EQ(failures, 14);
  EXPECT_EQ(snapshot(dir).at("a.txt"), "new-a");
}

TEST_F(FaultInjection, ZeroListsEveryPointAndFailsNone) {
  const fs::path dir = testing::make_temp_dir("fault-list");
  inject("0");
  ::testing::internal::CaptureStderr();
  write_file_atomic(dir / "x.txt", "x");
  const std::string listed = ::testing::internal::GetCapturedStderr();
  EXPECT_EQ(read_file(dir / "x.txt"), "x");
  for (const char* op : {"open", "write", "fsync", "rename"}) {
    EXPECT_NE(listed.find(std::string(": ") + op + " "), std::string::npos) << listed;
  }
  EXPECT_NE(listed.find("fault point 5: fsync"), std::string::npos) << listed;
}

TEST_F(FaultInjection, KillStopsTheProcessAtThatPointAndTheOldFileStays) {
  const fs::path dir = testing::make_temp_dir("fault-kill");
  const fs::path file = dir / "out.json";
  write_file_atomic(file, "old");
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::setenv("COHEX_FAULT_INJECT", "4:KILL", 1);  // just before the rename
    reload_fault_injection();
    write_file_atomic(file, "new");
    ::_exit(0);  // not reached
  }
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFSIGNALED(status));
  EXPECT_EQ(WTERMSIG(status), SIGKILL);
  EXPECT_EQ(read_file(file), "old");
}

TEST_F(FaultInjection, AMalformedSettingIsAUserError) {
  for (const char* bad : {"x", "-1", "3:EPERM", ":EIO", "1:"}) {
    SCOPED_TRACE(bad);
    ::setenv("COHEX_FAULT_INJECT", bad, 1);
    const std::string error = testing::user_error_of([] { reload_fault_injection(); });
    EXPECT_NE(error.find("COHEX_FAULT_INJECT: expected <n>[:ENOSPC|:EIO|:KILL]"), std::string::npos)
        << error;
  }
}

}  // namespace
}  // namespace cohex
