// The paths commands print are joined with one separator whatever the user's --out ends with:
// `--out dir/` prints dir/report.md, never dir//report.md.

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "core/file_util.h"
#include "core/pair_record.h"
#include "tests/testing.h"

namespace cohex {
namespace {
namespace fs = std::filesystem;
using testing::run_cohex;
using testing::shell_quote;

TEST(TrustAtTheSeams, PrintedPathsHaveNoDoubleSlash) {
  const fs::path dir = testing::make_temp_dir("printed-paths");
  const fs::path coexp = testing::coexp_dir();
  const fs::path test_csv = coexp / "preprocessed" / "test.csv";
  std::string predictions;
  for (size_t i = 0; i < read_pairs_tsv(test_csv.string()).size(); ++i) {
    predictions += "{\"label\": \"N\"}\n";
  }
  write_file_atomic(dir / "predictions.jsonl", predictions);
  // Each command with an --out that ends in a separator, and the file it must name.
  const std::string out = dir.string() + "/";
  const std::vector<std::pair<std::string, std::string>> commands = {
      {"eval --data " + shell_quote(test_csv.string()) + " --predictions " +
           shell_quote((dir / "predictions.jsonl").string()) + " --out " +
           shell_quote(out + "report/"),
       (dir / "report" / "report.md").string()},
      {"split --rf " + shell_quote((coexp / "RoboFail_generated.json").string()) + " --cf " +
           shell_quote((coexp / "CounterFactual_generated.json").string()) + " --out " +
           shell_quote(out + "split/"),
       (dir / "split" / "train.csv").string()},
      {"export --checkpoint " +
           shell_quote((testing::fixtures_dir() / "deberta-v3-tiny").string()) + " --out " +
           shell_quote(out + "export/"),
       (dir / "export").string()},
  };
  for (const auto& [command, named] : commands) {
    SCOPED_TRACE(command);
    auto r = run_cohex(command);
    ASSERT_EQ(r.exit_code, 0) << r.output;
    EXPECT_EQ(r.output.find("//"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find(named), std::string::npos) << r.output;
  }
}

}  // namespace
}  // namespace cohex
