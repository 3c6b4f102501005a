#include "core/output_dir.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>

#include "core/error.h"
#include "core/file_util.h"
#include "tests/testing.h"

namespace cohex {
namespace {
namespace fs = std::filesystem;

OutputDirRule rule(const std::string& command, bool force = false) {
  OutputDirRule r;
  r.command = command;
  r.force = force;
  return r;
}

class OutputDirTest : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = testing::make_temp_dir("output-dir");
    old_cwd_ = fs::current_path();
  }
  void TearDown() override { fs::current_path(old_cwd_); }
  fs::path root_;
  fs::path old_cwd_;
};

TEST_F(OutputDirTest, AbsentAndEmptyFoldersMayBeWritten) {
  EXPECT_EQ(check_output_dir(root_ / "new", rule("eval")), OutputDirState::kAbsent);
  fs::create_directories(root_ / "empty");
  EXPECT_EQ(check_output_dir(root_ / "empty", rule("eval")), OutputDirState::kEmpty);
}

TEST_F(OutputDirTest, OnlyTheSameCommandsOutputIsOurs) {
  const fs::path dir = root_ / "out";
  fs::create_directories(dir);
  write_output_marker(dir, "split");
  write_file_atomic(dir / "train.csv", "x\n");
  EXPECT_EQ(output_dir_owner(dir), "split");
  EXPECT_EQ(check_output_dir(dir, rule("split")), OutputDirState::kOurs);
  const std::string msg = testing::user_error_of([&] { check_output_dir(dir, rule("eval")); });
  EXPECT_NE(msg.find("the output of `cohex split`"), std::string::npos) << msg;
  EXPECT_EQ(check_output_dir(dir, rule("eval", /*force=*/true)), OutputDirState::kForeign);
}

TEST_F(OutputDirTest, ForeignFilesAreNamedAndRefusedWithoutForce) {
  const fs::path dir = root_ / "precious";
  fs::create_directories(dir / "sub");
  for (const char* f : {"a.txt", "b.txt", "c.txt", "d.txt", "thesis.txt"}) {
    write_file_atomic(dir / f, "x");
  }
  const std::string msg = testing::user_error_of([&] { check_output_dir(dir, rule("explain")); });
  EXPECT_NE(msg.find(dir.string()), std::string::npos) << msg;
  EXPECT_NE(msg.find("a.txt, b.txt, c.txt, d.txt and 2 more"), std::string::npos) << msg;
  EXPECT_NE(msg.find("--force"), std::string::npos) << msg;
  EXPECT_EQ(check_output_dir(dir, rule("explain", true)), OutputDirState::kForeign);
}

TEST_F(OutputDirTest, LegacyRunInfoCountsAsTheMarker) {
  const fs::path dir = root_ / "old-report";
  write_file_atomic(dir / "report.json", "{}");
  write_file_atomic(dir / "run_info.json",
                    R"({"cohex_version": "0.1.0", "command": "cohex eval --data x --out y"})");
  EXPECT_EQ(output_dir_owner(dir), "eval");
  EXPECT_EQ(check_output_dir(dir, rule("eval")), OutputDirState::kOurs);
  // A run_info.json that is not cohex's proves nothing.
  write_file_atomic(dir / "run_info.json", R"({"command": "cohex eval"})");
  EXPECT_EQ(output_dir_owner(dir), "");
  write_file_atomic(dir / "run_info.json", "not json");
  EXPECT_EQ(output_dir_owner(dir), "");
}

TEST_F(OutputDirTest, WorkingDirectoryParentsHomeAndInputsAreNeverTaken) {
  const fs::path cwd = root_ / "work" / "here";
  fs::create_directories(cwd);
  fs::current_path(cwd);
  for (const char* p : {".", "..", "./", "../..", ""}) {
    SCOPED_TRACE(p);
    EXPECT_NE(testing::user_error_of([&] { check_output_dir(p, rule("eval", true)); }), "");
  }
  EXPECT_NE(testing::user_error_of([&] {
              check_output_dir(cwd, rule("eval", true));
            }).find("working directory"),
            std::string::npos);
  EXPECT_EQ(check_output_dir("sub", rule("eval")), OutputDirState::kAbsent);

  OutputDirRule r = rule("eval", true);
  r.inputs = {(root_ / "data" / "test.csv").string()};
  fs::create_directories(root_ / "data");
  write_file_atomic(root_ / "data" / "test.csv", "x");
  EXPECT_NE(
      testing::user_error_of([&] { check_output_dir(root_ / "data", r); }).find("holds the input"),
      std::string::npos);
  EXPECT_NE(testing::user_error_of([&] { check_output_dir(root_ / "data" / "test.csv", r); }), "");
  // A trailing slash or a `..` detour names the same folder.
  EXPECT_NE(testing::user_error_of([&] { check_output_dir((root_ / "data").string() + "/", r); }),
            "");
  EXPECT_NE(testing::user_error_of([&] { check_output_dir(root_ / "work" / ".." / "data", r); }),
            "");
  // Beside the input is fine.
  EXPECT_EQ(check_output_dir(root_ / "data-out", r), OutputDirState::kAbsent);

  if (const char* home = std::getenv("HOME"); home != nullptr && fs::is_directory(home)) {
    EXPECT_NE(testing::user_error_of([&] { check_output_dir(home, rule("eval", true)); }), "");
  }
}

TEST_F(OutputDirTest, AFileIsRefused) {
  write_file_atomic(root_ / "notes.txt", "x");
  EXPECT_NE(testing::user_error_of([&] {
              check_output_dir(root_ / "notes.txt", rule("eval", true));
            }).find("is a file"),
            std::string::npos);
}

TEST_F(OutputDirTest, WriteOutputDirAddsTheMarkerAndKeepsTheOldFolderOnFailure) {
  const fs::path dir = root_ / "out";
  write_output_dir(dir, rule("eval"),
                   [](const fs::path& tmp) { write_file_atomic(tmp / "report.json", "{}"); });
  EXPECT_EQ(output_dir_owner(dir), "eval");
  EXPECT_THROW(
      write_output_dir(dir, rule("eval"), [](const fs::path&) { throw UserError("fill failed"); }),
      UserError);
  EXPECT_EQ(read_file(dir / "report.json"), "{}");
  int entries = 0;
  for (const auto& e : fs::directory_iterator(root_)) entries += e.path() != root_ / "out";
  EXPECT_EQ(entries, 0) << "a temporary folder was left behind";
}

TEST_F(OutputDirTest, ClaimCreatesTheFolderWithItsMarker) {
  const fs::path dir = root_ / "run";
  EXPECT_EQ(claim_output_dir(dir, rule("train")), OutputDirState::kAbsent);
  EXPECT_EQ(output_dir_owner(dir), "train");
  EXPECT_EQ(claim_output_dir(dir, rule("train")), OutputDirState::kOurs);
}

TEST_F(OutputDirTest, RelocateRewritesRecordedPathsInTextFilesOnly) {
  const fs::path dir = root_ / ".out.tmp-1-0";
  write_file_atomic(dir / "a" / "report.md",
                    "data: " + dir.string() + "/x.csv and " + dir.string() + "/y.csv\n");
  write_file_atomic(dir / "model.safetensors", dir.string());
  relocate_recorded_paths(dir, dir.string(), "/final/out");
  EXPECT_EQ(read_file(dir / "a" / "report.md"), "data: /final/out/x.csv and /final/out/y.csv\n");
  EXPECT_EQ(read_file(dir / "model.safetensors"), dir.string());
}

}  // namespace
}  // namespace cohex
