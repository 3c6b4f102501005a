#pragma once
// The table of every shell example of README.md and docs/*.md, for
// tests/readme_examples_integration_test.cpp, which runs them: each command exactly as its pages
// have it, with the only changes made to it, each with its reason: a placeholder given a value
// (DIR, MODEL, ...), an optional `[...]` dropped, and for commands that take minutes to hours on
// 2 cores a scale-down written out (`--count 20000` -> `--count 300`, `--dry-run`,
// `--steps 1`); or "not run", with why (the network, other hosts, the test suite itself).

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "tests/testing.h"

namespace cohex::readme_examples {

/// One change made to a page's command before it runs.
struct Edit {
  std::string from;  // text of the page's command (must occur in it)
  std::string to;    // what runs instead
};

/// What a command must have done beyond exiting 0 (its output; the folder it ran in).
using Check =
    std::function<void(const testing::CommandResult& result, const std::filesystem::path& cwd)>;

struct Example {
  std::vector<std::string> pages;  // the pages that show it ("README.md", "docs/training.md")
  std::string command;             // as the pages have it, continuations joined by a space
  std::vector<Edit> edits;         // applied in order
  std::string why;                 // the reason for the edits, or why the command is not run
  bool run = true;                 // false: listed, not run (the reason in `why`)
  Check check;                     // beyond exit 0
};

/// The pages' examples, in the order the commands must run (later ones read earlier outputs).
std::vector<Example> examples();

}  // namespace cohex::readme_examples
