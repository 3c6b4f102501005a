#pragma once
// How `cohex` presents itself: the help layout of every command (HelpFormatter), the one-line
// summaries `cohex --help` lists, and the messages of command-line mistakes (a mistyped command
// or flag named with the nearest valid one). Defined in cli/help.cpp and cli/flag_errors.cpp.

#include <CLI/CLI.hpp>
#include <map>
#include <string>

namespace cohex::cli {

/// The help of every cohex command, at most kWidth columns a line:
///
///     <description, word-wrapped>
///
///     Usage: cohex quickstart [OPTIONS]
///
///     Options:
///       --minutes X       time budget on 2 cores ... (default: 10)
///       --no-paper-split  do not train on the authors' split even when it is found
///
/// An option shows its names and, when it takes a value, a placeholder: N for a whole number,
/// X for a number, the option_text() when one is set (`--set KEY=VALUE`), else the last word of
/// the option's name in capitals (`--config CONFIG`, `--exclude-task-types TYPES`); "(required)"
/// and "(default: V)" end its description.
/// A command's subcommands are listed one line each, name and summary (set_summary), under
/// their group() headings in the order the groups first appear.
class HelpFormatter : public CLI::Formatter {
 public:
  static constexpr size_t kWidth = 100;

  /// The one line `command` (its path below cohex, e.g. "train" or "data stats") has in its
  /// parent's list; without one, the list shows the description's first sentence.
  void set_summary(const std::string& command, const std::string& summary);

  std::string make_help(const CLI::App* app,
                        std::string name,
                        CLI::AppFormatMode mode) const override;

 private:
  std::string summary_of(const CLI::App* sub, size_t width) const;
  std::string make_subcommand_list(const CLI::App* app) const;

  std::map<std::string, std::string> summaries_;
};

/// "cohex", "cohex train", "cohex data stats": the command line that reaches `app`.
std::string command_path(const CLI::App* app);

/// Adds, in front of its other checks, an "expected a number" check to every option of `app`
/// and its subcommands that takes a number, so that `--minutes one` says so instead of a range
/// in the limits of double.
void check_numbers(CLI::App* app);

/// The message of a command-line mistake that `app.parse` threw as `e`, without the "cohex:
/// error: " prefix: an unknown command or option with the nearest valid spelling ("unknown
/// command 'quikstart'; did you mean 'quickstart'?"), a missing command with the choices, else
/// CLI11's own message; then a line naming the `--help` to read.
std::string parse_error_message(const CLI::App& app, const CLI::ParseError& e);

}  // namespace cohex::cli
