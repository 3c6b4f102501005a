// The libraries' one-way dependencies (docs/development.md draws them): every `#include "X/..."`
// of a library's own sources names a folder that library may depend on. Tests and test
// fixtures may reach higher (a rules test labels generated data), so only the library sources
// are checked.

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <string>

#include "tests/testing.h"

namespace cohex {
namespace {

namespace fs = std::filesystem;

// Folder -> the folders its library may include (besides itself).
const std::map<std::string, std::set<std::string>>& allowed() {
  static const std::map<std::string, std::set<std::string>> kAllowed = {
      {"core", {}},
      {"model", {"core"}},
      {"data", {"core"}},
      {"rules", {"core", "data"}},
      {"generator", {"core", "data", "rules"}},
      {"eval", {"core", "model", "data", "rules"}},
      {"train", {"core", "model", "data", "eval"}},
      {"explain", {"core", "model", "data", "rules", "generator", "eval"}},
      {"pipeline", {"core", "model", "data", "rules", "generator", "eval", "train"}},
      {"serve", {"core", "model", "data", "rules", "eval", "explain"}},
      {"cli",
       {"core", "model", "data", "rules", "generator", "eval", "train", "explain", "pipeline",
        "serve"}},
      {"python",
       {"core", "model", "data", "rules", "generator", "eval", "train", "explain", "pipeline"}},
  };
  return kAllowed;
}

bool is_test_source(const fs::path& p) {
  const std::string name = p.filename().string();
  return name.find("_test.cpp") != std::string::npos || name.rfind("test_fixtures", 0) == 0;
}

// "FILE:LINE includes DIR/..." for every include of `file` outside `may`.
std::vector<std::string> violations(const fs::path& file,
                                    const std::string& folder,
                                    const std::set<std::string>& may) {
  static const std::regex kInclude(R"(^\s*#\s*include\s+"([a-z_0-9]+)/)");
  std::vector<std::string> out;
  std::ifstream in(file);
  std::string line;
  for (int n = 1; std::getline(in, line); ++n) {
    std::smatch m;
    if (!std::regex_search(line, m, kInclude)) continue;
    const std::string dir = m[1];
    if (dir != folder && !may.count(dir)) {
      std::string below;
      for (const auto& d : may) below += (below.empty() ? "" : ", ") + d;
      out.push_back(file.filename().string() + ":" + std::to_string(n) + " includes " + dir +
                    "/, but " + folder + " may include only " +
                    (below.empty() ? std::string("itself") : below));
    }
  }
  return out;
}

TEST(Layers, EachLibraryIncludesOnlyTheLayersBelowIt) {
  int checked = 0;
  for (const auto& [folder, may] : allowed()) {
    const fs::path dir = testing::source_dir() / folder;
    ASSERT_TRUE(fs::is_directory(dir)) << dir;
    for (const auto& entry : fs::directory_iterator(dir)) {
      const fs::path& p = entry.path();
      if (p.extension() != ".cpp" && p.extension() != ".h") continue;
      if (is_test_source(p)) continue;
      ++checked;
      for (const auto& v : violations(p, folder, may)) ADD_FAILURE() << folder << "/" << v;
    }
  }
  EXPECT_GT(checked, 200) << "too few sources found under " << testing::source_dir();
}

TEST(Layers, TheCheckCatchesAnUpwardInclude) {
  const fs::path dir = testing::make_temp_dir("layers");
  const fs::path file = dir / "pairs.cpp";
  std::ofstream(file) << "#include \"data/pairs.h\"\n#include \"generator/generator.h\"\n";
  auto v = violations(file, "data", allowed().at("data"));
  ASSERT_EQ(v.size(), 1u);
  EXPECT_NE(v[0].find("pairs.cpp:2 includes generator/"), std::string::npos) << v[0];
  fs::remove_all(dir);
}

}  // namespace
}  // namespace cohex
