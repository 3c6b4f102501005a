// Every shell example of README.md and docs/*.md runs here as a reader types it. A command is a
// line of a ```sh block (```text blocks hold output and are not run), with its `\` continuations
// joined; blank lines and `#` comment lines are skipped. The commands run in the order of the
// table (tests/readme_examples.cpp), in one fresh folder laid out as a reader's checkout is:
// build/cohex (this build's command line, through the tests' fork server: testing::cohex_program),
// configs/ (the source tree's) and ../shared beside it.
//
// examples() lists every such command exactly as its pages have it, with the only changes made
// to it, each with its reason: a placeholder given a value (DIR, MODEL, ...), an optional
// `[...]` dropped, and for commands that take minutes to hours on 2 cores a scale-down written
// out (`--count 20000` -> `--count 300`, `--dry-run`, `--steps 1`); or "not run", with why (the
// network, other hosts, the test suite itself). A command on a page that the table does not
// list for that page fails EveryCommandIsListed, so a new example cannot go untested, and every
// edit must match the command, so an edit cannot silently stop applying. LinksResolve checks
// that every relative link of these pages names a file that exists and, with a `#fragment`, a
// heading of that page.
//
// The build and install commands (cmake --install, cpack, apt install) are not cohex
// commands; tests/install_integration_test.cpp installs and runs an installed cohex.
// (This file runs the CLI like run_cohex does, so CMake builds the binary first.)

#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <regex>
#include <string>
#include <vector>

#include "core/file_util.h"
#include "tests/command.h"
#include "tests/readme_examples.h"
#include "tests/testing.h"

namespace cohex {
namespace {
namespace fs = std::filesystem;
using readme_examples::Edit;
using readme_examples::Example;
using readme_examples::examples;
using testing::CommandResult;
using testing::shell_quote;

// The pages whose shell examples run here: README.md and every docs/*.md, relative to the
// source tree, sorted.
std::vector<std::string> pages() {
  std::vector<std::string> result = {"README.md"};
  std::vector<std::string> docs;
  for (const auto& entry : fs::directory_iterator(testing::source_dir() / "docs")) {
    if (entry.path().extension() == ".md")
      docs.push_back("docs/" + entry.path().filename().string());
  }
  std::sort(docs.begin(), docs.end());
  result.insert(result.end(), docs.begin(), docs.end());
  return result;
}

std::string strip(const std::string& s) {
  const size_t begin = s.find_first_not_of(' ');
  if (begin == std::string::npos) return "";
  return s.substr(begin, s.find_last_not_of(' ') - begin + 1);
}

// A page's commands: the lines of its ```sh blocks (indented as the fence is, e.g. in a list),
// `\` continuations joined by one space; blank and `#` lines skipped.
std::vector<std::string> page_commands(const std::string& page) {
  const std::vector<std::string> lines = split_lines(read_file(testing::source_dir() / page));
  std::vector<std::string> commands;
  bool in_sh = false;
  for (size_t i = 0; i < lines.size(); ++i) {
    const std::string line = strip(lines[i]);
    if (line.rfind("```", 0) == 0) {
      in_sh = !in_sh && line == "```sh";
      continue;
    }
    if (!in_sh || line.empty() || line[0] == '#') continue;
    std::string command = line;
    while (!command.empty() && command.back() == '\\' && i + 1 < lines.size()) {
      command = strip(command.substr(0, command.size() - 1));
      command += " " + strip(lines[++i]);
    }
    commands.push_back(command);
  }
  return commands;
}

bool shows(const Example& e, const std::string& page) {
  return std::find(e.pages.begin(), e.pages.end(), page) != e.pages.end();
}

TEST(ReadmeExamples, EveryCommandIsListed) {
  const std::vector<Example> table = examples();
  size_t total = 0;
  for (const std::string& page : pages()) {
    const std::vector<std::string> commands = page_commands(page);
    total += commands.size();
    for (const std::string& c : commands) {
      EXPECT_TRUE(std::any_of(table.begin(), table.end(),
                              [&](const Example& e) { return e.command == c && shows(e, page); }))
          << page << ": command not in this test's examples() (add it, run or with its reason):\n"
          << c;
    }
    for (const Example& e : table) {
      if (!shows(e, page)) continue;
      EXPECT_NE(std::find(commands.begin(), commands.end(), e.command), commands.end())
          << "listed here for " << page << " but no longer on it:\n"
          << e.command;
    }
  }
  EXPECT_GE(total, 40u) << "the pages' ```sh blocks were not found";
}

// GitHub's anchor of a heading: lower case, spaces to '-', punctuation but '-' and '_' dropped.
std::string anchor_of(const std::string& heading) {
  std::string anchor;
  for (unsigned char c : heading) {
    if (c == ' ') {
      anchor += '-';
    } else if (std::isalnum(c) || c == '-' || c == '_' || c >= 0x80) {
      anchor += static_cast<char>(std::tolower(c));
    }
  }
  return anchor;
}

std::vector<std::string> anchors_of(const fs::path& page) {
  std::vector<std::string> anchors;
  bool in_code = false;
  for (const std::string& line : split_lines(read_file(page))) {
    if (strip(line).rfind("```", 0) == 0) in_code = !in_code;
    if (in_code || line.rfind("#", 0) != 0) continue;
    anchors.push_back(anchor_of(strip(line.substr(line.find_first_not_of('#')))));
  }
  return anchors;
}

TEST(ReadmeExamples, LinksResolve) {
  const std::regex link(R"(\]\(([^)\s]+)\))");
  size_t checked = 0;
  for (const std::string& page : pages()) {
    const fs::path source = testing::source_dir() / page;
    const std::string text = read_file(source);
    for (auto m = std::sregex_iterator(text.begin(), text.end(), link); m != std::sregex_iterator();
         ++m) {
      const std::string target = (*m)[1];
      if (target.rfind("http://", 0) == 0 || target.rfind("https://", 0) == 0) continue;
      const size_t hash = target.find('#');
      const std::string file = target.substr(0, hash);
      const fs::path resolved = file.empty() ? source : source.parent_path() / file;
      ++checked;
      ASSERT_TRUE(fs::exists(resolved)) << page << ": the link " << target << " names no file";
      if (hash == std::string::npos || resolved.extension() != ".md") continue;
      const std::vector<std::string> anchors = anchors_of(resolved);
      EXPECT_NE(std::find(anchors.begin(), anchors.end(), target.substr(hash + 1)), anchors.end())
          << page << ": the link " << target << " names no heading of " << file;
    }
  }
  EXPECT_GE(checked, 30u) << "no links found";
}

TEST(ReadmeExamples, AnchorsAreGithubs) {
  EXPECT_EQ(anchor_of("Held-out task types (Table IV) travel with their split"),
            "held-out-task-types-table-iv-travel-with-their-split");
  EXPECT_EQ(anchor_of("Pairs, triplets and predictions"), "pairs-triplets-and-predictions");
}

TEST(ReadmeExamples, EveryCommandRunsAsWritten) {
  const fs::path root = testing::make_temp_dir("readme-examples");
  const fs::path cwd = root / "checkout";
  fs::create_directories(cwd / "build");
  fs::create_symlink(testing::cohex_program(), cwd / "build" / "cohex");
  fs::create_symlink(testing::source_dir() / "configs", cwd / "configs");
  // ../shared as beside a checkout; the coexp data through it (COHEX_COEXP_DIR unset).
  fs::create_symlink(fs::absolute(testing::coexp_dir().parent_path()), root / "shared");
  for (const Example& e : examples()) {
    SCOPED_TRACE(e.command);
    if (!e.run) {
      EXPECT_FALSE(e.why.empty());
      continue;
    }
    std::string command = e.command;
    for (const Edit& edit : e.edits) {
      const size_t at = command.find(edit.from);
      ASSERT_NE(at, std::string::npos) << "edit \"" << edit.from << "\" no longer applies";
      command.replace(at, edit.from.size(), edit.to);
    }
    const auto start = std::chrono::steady_clock::now();
    const CommandResult r = testing::run_command("cd " + shell_quote(cwd.string()) +
                                                 " && env -u COHEX_COEXP_DIR " + command);
    // Each command's wall time, so that a slow example is seen in the test log.
    std::printf("[%6.1f s] %s\n",
                std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(),
                command.c_str());
    ASSERT_EQ(r.exit_code, 0) << command << "\n" << r.output;
    if (e.check) e.check(r, cwd);
  }
}

}  // namespace
}  // namespace cohex
