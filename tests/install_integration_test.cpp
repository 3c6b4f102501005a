// `cmake --install` gives a cohex that runs from any working directory, with the
// SentencePiece shim and the configs it installed (not the source tree's).

#include <gtest/gtest.h>

#include <filesystem>

#include "core/file_util.h"
#include "core/json_fields.h"
#include "tests/command.h"
#include "tests/testing.h"

#ifndef COHEX_BUILD_DIR
#error "COHEX_BUILD_DIR must be defined"
#endif

namespace cohex {
namespace {
namespace fs = std::filesystem;
using testing::shell_quote;

TEST(Install, InstalledQuickstartRunsFromAnotherDirectory) {
  const fs::path top = testing::make_temp_dir("install");
  const fs::path prefix = top / "prefix";
  auto r = testing::run_command("cmake --install " + shell_quote(COHEX_BUILD_DIR) + " --prefix " +
                                shell_quote(prefix.string()));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  for (const char* f :
       {"bin/cohex", "lib/cohex/libcohex_spm.so", "share/cohex/configs/quickstart.json",
        "share/cohex/configs/datagen/all-tasks.json"}) {
    EXPECT_TRUE(fs::exists(prefix / f)) << f;
  }
  // Another working directory, and the binary by its installed path only.
  const fs::path work = top / "work";
  fs::create_directories(work);
  r = testing::run_command("cd " + shell_quote(work.string()) + " && " +
                           shell_quote((prefix / "bin/cohex").string()) +
                           " quickstart --count 40 --epochs 1 --max-train-pairs 20 --out qs");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("Table I"), std::string::npos) << r.output;
  EXPECT_TRUE(fs::exists(work / "qs" / "quickstart.md"));
  // It read the installed configs, not those of the tree it was built from.
  const Json summary = read_json_file((work / "qs" / "quickstart.json").string());
  const std::string config_file = summary.at("resolved").at("config_file").get<std::string>();
  EXPECT_EQ(config_file.rfind((prefix / "share/cohex/configs").string(), 0), 0u) << config_file;
}

}  // namespace
}  // namespace cohex
