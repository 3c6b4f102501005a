// Where the authors' data is found and how configs name files in it ("coexp:REL").

#include "core/paths.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <optional>
#include <string>

#include "core/error.h"
#include "tests/testing.h"

namespace cohex {
namespace {

// Sets COHEX_COEXP_DIR for one test and restores what was there.
class ScopedCoexpDir {
 public:
  explicit ScopedCoexpDir(const std::string& value) {
    if (const char* old = std::getenv("COHEX_COEXP_DIR")) old_ = old;
    setenv("COHEX_COEXP_DIR", value.c_str(), /*overwrite=*/1);
  }
  ~ScopedCoexpDir() {
    if (old_) {
      setenv("COHEX_COEXP_DIR", old_->c_str(), 1);
    } else {
      unsetenv("COHEX_COEXP_DIR");
    }
  }

 private:
  std::optional<std::string> old_;
};

TEST(CoexpPaths, OnlyThePrefixMarksAPathInTheAuthorsData) {
  EXPECT_TRUE(is_coexp_path("coexp:preprocessed/train.csv"));
  EXPECT_TRUE(is_coexp_path("coexp:"));
  EXPECT_FALSE(is_coexp_path("data/coexp:train.csv"));
  EXPECT_FALSE(is_coexp_path("coexp/preprocessed/train.csv"));
  EXPECT_FALSE(is_coexp_path(""));
}

TEST(CoexpPaths, ResolvesInsideCohexCoexpDirAndLeavesOtherPathsAlone) {
  const std::filesystem::path dir = testing::make_temp_dir("coexp-paths");
  ScopedCoexpDir env(dir.string());
  EXPECT_EQ(resolve_coexp_path("coexp:preprocessed/train.csv"),
            (dir / "preprocessed/train.csv").string());
  EXPECT_EQ(resolve_coexp_path("splits/train.csv", "c.json"), "splits/train.csv");
  EXPECT_EQ(resolve_coexp_path(""), "");
}

TEST(CoexpPaths, AMissingFolderIsAUserErrorNamingWhereAndThePath) {
  ScopedCoexpDir env("/nonexistent/coexp");
  try {
    resolve_coexp_path("coexp:preprocessed/val.csv", "train.json: data: key \"val\"");
    ADD_FAILURE() << "resolved without the data folder";
  } catch (const UserError& e) {
    const std::string what = e.what();
    EXPECT_EQ(what.rfind("train.json: data: key \"val\": coexp:preprocessed/val.csv: ", 0), 0u)
        << what;
    EXPECT_NE(what.find("COHEX_COEXP_DIR=/nonexistent/coexp"), std::string::npos) << what;
  }
  // A path outside the authors' data never looks for the folder.
  EXPECT_EQ(resolve_coexp_path("local/val.csv", "train.json"), "local/val.csv");
}

}  // namespace
}  // namespace cohex
