// The seams between the user and cohex: every mistake on the command line names itself and the
// nearest valid spelling, and every help text is plain (one line per command in `cohex --help`,
// no CLI11 artefacts in any command's help). The commands are read from `cohex --help`, so a
// new command is covered without a change here.

#include <gtest/gtest.h>

#include <filesystem>
#include <regex>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "core/file_util.h"
#include "tests/testing.h"

namespace cohex {
namespace {
namespace fs = std::filesystem;
using testing::run_cohex;
using testing::shell_quote;

constexpr size_t kMaxColumns = 100;

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) lines.push_back(line);
  return lines;
}

// Columns a line takes: its UTF-8 code points (help text has ⊨ and ⊥).
size_t columns(const std::string& line) {
  size_t n = 0;
  for (unsigned char c : line) n += (c & 0xC0) != 0x80;
  return n;
}

// The longest run of digits in `text` (a range printed in the limits of double has 300).
size_t longest_digit_run(const std::string& text) {
  size_t longest = 0;
  size_t run = 0;
  for (char c : text) {
    run = std::isdigit(static_cast<unsigned char>(c)) ? run + 1 : 0;
    longest = std::max(longest, run);
  }
  return longest;
}

struct Listed {
  std::string group;
  std::string name;
  std::string line;
};

// The commands a help text lists: the indented lines under each one-word heading ("Data:",
// "Commands:", ...) up to the next blank line, except under "Options:" and "Arguments:".
std::vector<Listed> listed_commands(const std::string& help) {
  std::vector<Listed> listed;
  std::string group;
  for (const std::string& line : lines_of(help)) {
    if (line.empty()) {
      group.clear();
    } else if (std::regex_match(line, std::regex("[A-Z][a-z]+:"))) {
      group = line.substr(0, line.size() - 1);
      if (group == "Options" || group == "Arguments") group.clear();
    } else if (!group.empty() && line.compare(0, 2, "  ") == 0) {
      const size_t end = line.find(' ', 2);
      listed.push_back({group, line.substr(2, end == std::string::npos ? end : end - 2), line});
    }
  }
  return listed;
}

TEST(TrustAtTheSeams, ErrorsPointTheRightWay) {
  const fs::path dir = testing::make_temp_dir("cli-help-errors");
  write_file_atomic(dir / "typo.json",
                    R"({"model": {"init": "m"}, "data": {"train": "t", "val": "v"},
                        "train": {"epoch": 1}, "output_dir": "out"})");
  const std::string paper =
      shell_quote((testing::source_dir() / "configs/train/paper.json").string());
  const std::vector<std::pair<std::string, std::vector<std::string>>> cases = {
      {"quikstart", {"cohex: error: unknown command 'quikstart'; did you mean 'quickstart'?"}},
      {"quickstart --minute 1", {"unknown option '--minute'; did you mean '--minutes'?"}},
      {"--thread 2 quickstart", {"unknown option '--thread'; did you mean '--threads'?"}},
      {"data stat x", {"unknown command 'data stat'; did you mean 'data stats'?"}},
      {"train --confg x", {"unknown option '--confg'; did you mean '--config'?"}},
      {"quickstart --minutes one", {"--minutes: expected a number, got 'one'"}},
      {"quickstart --minutes 0", {"--minutes: must be > 0, got '0'"}},
      {"bench --steps 1.5", {"--steps: expected a whole number, got '1.5'"}},
      {"explain --min-margin 2", {"--min-margin: must be from 0 to 1, got '2'"}},
      {"eval --batch-size 999999999999", {"--batch-size: '999999999999' is out of range"}},
      {"quickstart --minutes", {"--minutes: expected a value"}},
      {"launch", {"COMMAND is required", "See 'cohex launch --help'."}},
      {"data", {"a command is required after 'cohex data': stats, compare"}},
      {"train --config " + shell_quote((dir / "typo.json").string()),
       {"typo.json: train: unknown key \"epoch\"; did you mean \"epochs\"?"}},
      {"train --config " + paper + " --set train.epoch=1",
       {"--set train.epoch=1: unknown key \"epoch\" in train; did you mean \"epochs\"?"}},
      {"train --config " + paper + " --set trian.epochs=1",
       {"--set trian.epochs=1: unknown key \"trian\"; did you mean \"train\"?"}},
  };
  for (const auto& [args, expected] : cases) {
    const testing::CommandResult r = run_cohex(args);
    EXPECT_EQ(r.exit_code, 2) << args << "\n" << r.output;
    for (const std::string& words : expected) {
      EXPECT_NE(r.output.find(words), std::string::npos) << args << "\n" << r.output;
    }
    EXPECT_LE(longest_digit_run(r.output), 20u) << args << "\n" << r.output;
    // A --set mistake is not the file's.
    if (args.find("--set") != std::string::npos) {
      EXPECT_EQ(r.output.find("paper.json"), std::string::npos) << args << "\n" << r.output;
    }
  }
}

TEST(TrustAtTheSeams, HelpListsOneLinePerCommand) {
  const testing::CommandResult r = run_cohex("--help");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::vector<Listed> listed = listed_commands(r.output);
  std::vector<std::string> groups;
  for (const Listed& c : listed) {
    if (groups.empty() || groups.back() != c.group) groups.push_back(c.group);
    // One line: the name, then its summary on the same line, nothing wrapped below it.
    EXPECT_TRUE(std::regex_match(c.line, std::regex("  [a-z][a-z-]* {2,}[A-Z]\\S.*")))
        << "'" << c.line << "'\n"
        << r.output;
    EXPECT_LE(columns(c.line), kMaxColumns) << c.line;
  }
  EXPECT_EQ(groups,
            (std::vector<std::string>{"Data", "Training", "Evaluation", "Explanation", "Tools"}))
      << r.output;
  auto group_of = [&](const std::string& name) {
    for (const Listed& c : listed) {
      if (c.name == name) return c.group;
    }
    return std::string("(not listed)");
  };
  EXPECT_EQ(group_of("split"), "Data");
  EXPECT_EQ(group_of("train"), "Training");
  EXPECT_EQ(group_of("eval"), "Evaluation");
  EXPECT_EQ(group_of("quickstart"), "Evaluation");
  EXPECT_EQ(group_of("explain"), "Explanation");
  EXPECT_EQ(group_of("launch"), "Tools");
  EXPECT_GE(listed.size(), 18u) << r.output;
  // The usage names the program as a user types it, not the path it ran from.
  EXPECT_NE(r.output.find("Usage: cohex [OPTIONS] COMMAND"), std::string::npos) << r.output;
}

TEST(TrustAtTheSeams, NoHelpTextHasCli11Artefacts) {
  const testing::CommandResult top = run_cohex("--help");
  ASSERT_EQ(top.exit_code, 0) << top.output;
  // Every command, and the commands of every command that has some (data stats, ...).
  std::vector<std::string> commands;
  for (const Listed& c : listed_commands(top.output)) commands.push_back(c.name);
  ASSERT_GE(commands.size(), 18u) << top.output;
  // CLI11's type and check names (TEXT, INT:POSITIVE, TEXT:FILE), flag defaults
  // (--every-step{false}) and its capitalised labels.
  const std::regex artefact(
      "\\{(true|false)\\}|\\b(TEXT|INT|UINT|FLOAT|BOOLEAN)\\b|"
      ":(FILE|DIR|PATH|POSITIVE|NONNEGATIVE|NUMBER)\\b|\\bREQUIRED\\b|Excludes:|Needs:|\\[Option");
  std::vector<std::string> helps = {""};
  for (size_t i = 0; i < commands.size(); ++i) helps.push_back(commands[i]);
  for (size_t i = 0; i < helps.size(); ++i) {
    const std::string args = helps[i].empty() ? "--help" : helps[i] + " --help";
    const testing::CommandResult r = run_cohex(args);
    ASSERT_EQ(r.exit_code, 0) << args << "\n" << r.output;
    EXPECT_NE(r.output.find("Usage: cohex" + (helps[i].empty() ? "" : " " + helps[i])),
              std::string::npos)
        << args << "\n"
        << r.output;
    for (const std::string& line : lines_of(r.output)) {
      EXPECT_FALSE(std::regex_search(line, artefact)) << args << ": '" << line << "'";
      EXPECT_LE(columns(line), kMaxColumns) << args << ": '" << line << "'";
      EXPECT_EQ(line.find_last_not_of(' ') + 1, line.size()) << args << ": trailing blanks";
    }
    if (!helps[i].empty()) {
      for (const Listed& sub : listed_commands(r.output))
        helps.push_back(helps[i] + " " + sub.name);
    }
  }
  EXPECT_GT(helps.size(), commands.size() + 1) << "no command's own commands were checked";
}

}  // namespace
}  // namespace cohex
