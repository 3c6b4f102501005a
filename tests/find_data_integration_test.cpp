// scripts/find_data.sh, the step of scripts/bootstrap.sh that makes sure the authors' data is
// there before anything is built: found where cohex looks, else downloaded by data/fetch.sh and
// sha256-checked, else one message saying where to put it and exit status 3. Each test points
// it at an empty checkout in a temp folder; none touches the network (downloads come from a
// closed localhost port or a file:// folder).

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "tests/command.h"
#include "tests/testing.h"

namespace cohex {
namespace {
namespace fs = std::filesystem;
using testing::shell_quote;

// find_data.sh on `root` with COHEX_COEXP_DIR unset and the download folder `url`; stdout and
// stderr together.
testing::CommandResult find_data(const fs::path& root, const std::string& url) {
  return testing::run_command(
      "env -u COHEX_COEXP_DIR COHEX_COEXP_URL=" + shell_quote(url) + " " +
      shell_quote((testing::source_dir() / "scripts/find_data.sh").string()) + " " +
      shell_quote(root.string()));
}

const char* const kFiles[] = {"RoboFail_generated.json",       "RoboFail_generated_w_SRL.json",
                              "CounterFactual_generated.json", "preprocessed/train.csv",
                              "preprocessed/val.csv",          "preprocessed/test.csv"};

TEST(FindData, WithoutDataOrNetworkStopsWithOneMessage) {
  const fs::path root = testing::make_temp_dir("find-data") / "clone";
  fs::create_directories(root);
  const auto r = find_data(root, "http://127.0.0.1:9");
  EXPECT_EQ(r.exit_code, 3) << r.output;
  // One message: it names the failure, where the files go and how to go on, and nothing of
  // fetch.sh's progress lines comes before it.
  EXPECT_EQ(r.output.rfind("find_data: the authors' data was not found and could not be "
                           "downloaded (curl: ",
                           0),
            0u)
      << r.output;
  EXPECT_EQ(testing::count_of(r.output, "find_data:"), 1) << r.output;
  EXPECT_EQ(testing::count_of(r.output, "fetch.sh: "), 0) << r.output;
  EXPECT_NE(r.output.find((root / "data/coexp/").string()), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("COHEX_COEXP_DIR"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("then run scripts/bootstrap.sh again"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(root / "data")) << "nothing is installed when the download fails";
}

TEST(FindData, ChecksumMismatchInstallsNothing) {
  const fs::path tmp = testing::make_temp_dir("find-data");
  const fs::path mirror = tmp / "mirror", root = tmp / "clone";
  fs::create_directories(mirror / "preprocessed");
  fs::create_directories(root);
  for (const char* f : kFiles) std::ofstream(mirror / f) << "not the authors' bytes\n";
  const auto r = find_data(root, "file://" + mirror.string());
  EXPECT_EQ(r.exit_code, 3) << r.output;
  EXPECT_NE(r.output.find("(fetch.sh: checksum mismatch; nothing was installed)"),
            std::string::npos)
      << r.output;
  EXPECT_EQ(testing::count_of(r.output, "find_data:"), 1) << r.output;
  EXPECT_FALSE(fs::exists(root / "data"));
}

// With the authors' files behind the download folder, they are fetched, checked and installed
// into the checkout's data/coexp/, and a second run finds them there without downloading.
TEST(FindData, DownloadsIntoDataCoexpThenFindsIt) {
  const fs::path coexp = testing::coexp_dir();
  const fs::path root = testing::make_temp_dir("find-data") / "clone";
  fs::create_directories(root);
  const auto first = find_data(root, "file://" + coexp.string());
  ASSERT_EQ(first.exit_code, 0) << first.output;
  EXPECT_NE(first.output.find("downloaded the authors' data into"), std::string::npos)
      << first.output;
  for (const char* f : kFiles) EXPECT_TRUE(fs::exists(root / "data/coexp" / f)) << f;
  const auto again = find_data(root, "http://127.0.0.1:9");
  EXPECT_EQ(again.exit_code, 0) << again.output;
  EXPECT_EQ(again.output, fs::canonical(root / "data/coexp").string() + "\n");
}

// A named COHEX_COEXP_DIR without the data is refused rather than passed over.
TEST(FindData, NamedFolderWithoutTheDataIsRefused) {
  const fs::path root = testing::make_temp_dir("find-data");
  const auto r = testing::run_command(
      "COHEX_COEXP_DIR=" + shell_quote(root.string()) + " COHEX_COEXP_URL=http://127.0.0.1:9 " +
      shell_quote((testing::source_dir() / "scripts/find_data.sh").string()) + " " +
      shell_quote(root.string()));
  EXPECT_EQ(r.exit_code, 3) << r.output;
  EXPECT_NE(r.output.find("COHEX_COEXP_DIR=" + root.string() + " does not hold the authors' data"),
            std::string::npos)
      << r.output;
}

}  // namespace
}  // namespace cohex
