// docs/cli.md is the binary's own help: scripts/cli_reference.sh writes it from `cohex --help`
// and every `cohex CMD --help`. This test runs the script on this build's binary (the way
// run_cohex runs the CLI) and fails when the committed page differs, naming each command whose
// help changed and the lines that were added or removed (a new flag shows as "+ --flag ..."),
// so a flag added without regenerating the page fails CI.

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "core/file_util.h"
#include "tests/command.h"
#include "tests/testing.h"

namespace cohex {
namespace {
namespace fs = std::filesystem;
using testing::shell_quote;

// The page's sections by their "## cohex ..." heading (the text before the first under "").
std::map<std::string, std::vector<std::string>> sections(const std::string& page) {
  std::map<std::string, std::vector<std::string>> result;
  std::string heading;
  for (const std::string& line : split_lines(page)) {
    if (line.rfind("## ", 0) == 0) {
      heading = line.substr(3);
      result[heading];
      continue;
    }
    result[heading].push_back(line);
  }
  return result;
}

// What differs between the committed page and the regenerated one, per command: "" when they
// are the same.
std::string reference_diff(const std::string& committed, const std::string& generated) {
  const auto old_sections = sections(committed);
  const auto new_sections = sections(generated);
  std::string message;
  for (const auto& [heading, new_lines] : new_sections) {
    auto it = old_sections.find(heading);
    if (it == old_sections.end()) {
      message += "`" + heading + "` is not in docs/cli.md\n";
      continue;
    }
    if (it->second == new_lines) continue;
    message += heading + ":\n";
    for (const std::string& line : new_lines) {
      if (std::find(it->second.begin(), it->second.end(), line) == it->second.end()) {
        message += "  + " + line + "\n";
      }
    }
    for (const std::string& line : it->second) {
      if (std::find(new_lines.begin(), new_lines.end(), line) == new_lines.end()) {
        message += "  - " + line + "\n";
      }
    }
    if (message.size() >= 2 && message.compare(message.size() - 2, 2, ":\n") == 0) {
      message += "  (the same lines in another order)\n";
    }
  }
  for (const auto& [heading, lines] : old_sections) {
    if (new_sections.count(heading) == 0) message += "`" + heading + "` is no command any more\n";
  }
  return message;
}

TEST(CliReference, DocsCliMdIsTheBinarysHelp) {
  const fs::path dir = testing::make_temp_dir("cli-reference");
  const fs::path generated = dir / "cli.md";
  const testing::CommandResult r = testing::run_command(
      shell_quote((testing::source_dir() / "scripts" / "cli_reference.sh").string()) + " " +
      shell_quote(testing::cohex_program()) + " " + shell_quote(generated.string()));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string fresh = read_file(generated);
  ASSERT_NE(fresh.find("## cohex train"), std::string::npos) << fresh;
  const std::string committed = read_file(testing::source_dir() / "docs" / "cli.md");
  EXPECT_EQ(reference_diff(committed, fresh), "")
      << "docs/cli.md is not the binary's help; run scripts/cli_reference.sh";
  EXPECT_EQ(committed, fresh) << "docs/cli.md differs (outside the commands' sections); run "
                                 "scripts/cli_reference.sh";
  // The config reference beside it: the field tables' keys, defaults and meanings.
  const std::string config = read_file(dir / "config-reference.md");
  EXPECT_NE(config.find("| `epochs` | integer |"), std::string::npos) << config;
  EXPECT_NE(config.find("## Pre-training configs"), std::string::npos) << config;
  EXPECT_EQ(read_file(testing::source_dir() / "docs" / "config-reference.md"), config)
      << "docs/config-reference.md is not `cohex config-reference`; run scripts/cli_reference.sh";
}

TEST(CliReference, ANewFlagIsNamedWithItsCommand) {
  const std::string committed =
      "# Command-line reference\n\n## cohex train\n\n```text\n  --config CONFIG  training "
      "config\n```\n";
  const std::string with_flag =
      "# Command-line reference\n\n## cohex train\n\n```text\n  --config CONFIG  training "
      "config\n  --new-flag N     something new\n```\n\n## cohex fresh\n";
  const std::string diff = reference_diff(committed, with_flag);
  EXPECT_NE(diff.find("cohex train:\n  +   --new-flag N"), std::string::npos) << diff;
  EXPECT_NE(diff.find("`cohex fresh` is not in docs/cli.md"), std::string::npos) << diff;
  EXPECT_NE(reference_diff(with_flag, committed).find("`cohex fresh` is no command any more"),
            std::string::npos);
  EXPECT_EQ(reference_diff(committed, committed), "");
}

}  // namespace
}  // namespace cohex
