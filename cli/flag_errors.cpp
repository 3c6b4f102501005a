// Command-line mistakes said plainly: numbers checked with messages that name what was expected
// (not CLI11's ranges in the limits of double), and unknown commands and options named with the
// nearest valid spelling (see cli/help.h).

#include <fmt/format.h>

#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <regex>
#include <string>
#include <vector>

#include "cli/commands.h"
#include "cli/help.h"
#include "core/suggest.h"

namespace cohex::cli {

namespace {

// `text` as a finite double; false when it is not one.
bool parse_number(const std::string& text, double* value) {
  if (text.empty() || std::isspace(static_cast<unsigned char>(text[0]))) return false;
  char* end = nullptr;
  errno = 0;
  *value = std::strtod(text.c_str(), &end);
  return end == text.c_str() + text.size() && errno != ERANGE && std::isfinite(*value);
}

// What is wrong with `text` as a value of CLI11 type `type` (INT, UINT or FLOAT); "" when
// nothing is.
std::string number_problem(const std::string& text, const std::string& type) {
  double value = 0;
  if (!parse_number(text, &value)) return "expected a number, got '" + text + "'";
  if (type == "FLOAT") return "";
  const size_t digits = text[0] == '-' || text[0] == '+' ? 1 : 0;
  const bool whole =
      text.size() > digits && text.find_first_not_of("0123456789", digits) == std::string::npos;
  if (!whole) return "expected a whole number, got '" + text + "'";
  if (type == "UINT" && text[0] == '-') return "expected a whole number >= 0, got '" + text + "'";
  return "";
}

// A bound as a user writes it: 4294967295, not 4.29497e+09.
std::string show(double v) {
  if (v == std::trunc(v) && std::fabs(v) < 1e15) return fmt::format("{:.0f}", v);
  return fmt::format("{:g}", v);
}

CLI::Validator number_check(std::function<std::string(double, const std::string&)> check) {
  CLI::Validator v(
      [check](std::string& text) {
        double value = 0;
        if (!parse_number(text, &value)) return "expected a number, got '" + text + "'";
        return check(value, text);
      },
      /*validator_desc=*/"");
  v.non_modifying();
  return v;
}

// CLI11's own range message ("--minutes: Value 0 not in range 0.000000 to 1797...0.000000", as a
// CLI::PositiveNumber, NonNegativeNumber or Range check says it) in the words of
// number_in_range; "" when `what` is not one.
std::string plain_range_message(const std::string& what) {
  static const std::regex kRange("(\\S+): Value (.*) not in range (\\S+) to (\\S+)");
  std::smatch m;
  double low = 0;
  double high = 0;
  double value = 0;
  if (!std::regex_match(what, m, kRange) || !parse_number(m[3].str(), &low) ||
      !parse_number(m[4].str(), &high)) {
    return "";
  }
  const std::string got = ", got '" + m[2].str() + "'";
  if (high < 1e300) return m[1].str() + ": must be from " + show(low) + " to " + show(high) + got;
  // PositiveNumber's lower bound (the smallest double) prints as 0.000000, as NonNegativeNumber's
  // 0 does; only the positive check refuses a 0.
  if (low == 0 && parse_number(m[2].str(), &value) && value == 0) {
    return m[1].str() + ": must be > 0" + got;
  }
  return m[1].str() + ": must be >= " + show(low) + got;
}

void add_option_names(const CLI::App* app, std::vector<std::string>* names) {
  for (const CLI::Option* opt : app->get_options()) {
    for (const std::string& s : opt->get_snames()) names->push_back("-" + s);
    for (const std::string& l : opt->get_lnames()) names->push_back("--" + l);
  }
}

}  // namespace

CLI::Validator positive_number() {
  return number_check([](double v, const std::string& text) {
    return v > 0 ? std::string() : "must be > 0, got '" + text + "'";
  });
}

CLI::Validator non_negative_number() {
  return number_check([](double v, const std::string& text) {
    return v >= 0 ? std::string() : "must be >= 0, got '" + text + "'";
  });
}

CLI::Validator number_in_range(double low, double high) {
  return number_check([low, high](double v, const std::string& text) {
    if (v >= low && v <= high) return std::string();
    return "must be from " + show(low) + " to " + show(high) + ", got '" + text + "'";
  });
}

void check_numbers(CLI::App* app) {
  for (CLI::Option* opt : app->get_options()) {
    if (opt->get_expected_max() == 0) continue;  // a flag
    const std::string type = opt->get_type_name().substr(0, opt->get_type_name().find(':'));
    if (type != "INT" && type != "UINT" && type != "FLOAT") continue;
    CLI::Validator v([type](std::string& text) { return number_problem(text, type); }, "");
    v.non_modifying();
    opt->transform(v);  // in front of the option's own checks
  }
  for (CLI::App* sub : app->get_subcommands([](CLI::App*) { return true; })) check_numbers(sub);
}

std::string parse_error_message(const CLI::App& app, const CLI::ParseError& e) {
  // The command the mistake is in: the deepest one parsed. Arguments no command took end up
  // with cohex itself (fallthrough), or with the command that has no room for them.
  const CLI::App* command = &app;
  while (!command->get_subcommands().empty()) command = command->get_subcommands().front();
  std::vector<std::string> extras = app.remaining();
  for (const CLI::App* c = command; c != &app; c = c->get_parent()) {
    for (const std::string& r : c->remaining()) extras.push_back(r);
  }
  std::vector<std::string> commands;
  for (const CLI::App* sub : command->get_subcommands({})) commands.push_back(sub->get_name());
  const std::string path = command_path(command);
  const std::string help = "\nSee '" + path + " --help'.";
  const std::string prefix = command == &app ? "" : path.substr(path.find(' ') + 1) + " ";
  if (!commands.empty()) {
    // An unknown command: the first word where one belongs.
    for (const std::string& word : extras) {
      if (!word.empty() && word[0] == '-') continue;
      const std::string match = closest_match(word, commands);
      return "unknown command '" + prefix + word + "'" +
             (match.empty() ? "" : "; did you mean '" + prefix + match + "'?") + help;
    }
  }
  for (const std::string& arg : extras) {
    if (arg.size() < 2 || arg[0] != '-' || arg == "--") continue;
    // An unknown option: the nearest of those this command accepts, its parents' included.
    const std::string name = arg.substr(0, arg.find('='));
    if (name == "--quantize") {
      // Commands that train (train, pretrain, quickstart, recipe, experiment, launch) run their
      // models in float32 or bf16: int8 layers have no gradient.
      return "cohex " + prefix +
             "does not take --quantize: int8 quantization is for inference only (cohex predict, "
             "explain, eval --model, bench --mode infer); training runs in float32, or bf16 "
             "with train.bf16" +
             help;
    }
    std::vector<std::string> names;
    for (const CLI::App* c = command; c != nullptr; c = c->get_parent())
      add_option_names(c, &names);
    return "unknown option '" + name + "'" + did_you_mean(name, names) + help;
  }
  if (!extras.empty()) return "unexpected argument '" + extras.front() + "'" + help;
  if (dynamic_cast<const CLI::RequiredError*>(&e) != nullptr && !commands.empty() &&
      command->get_subcommands().empty()) {
    if (command == &app) return "a command is required" + help;
    return fmt::format("a command is required after '{}': {}{}", path, fmt::join(commands, ", "),
                       help);
  }
  const std::string what = e.what();
  if (dynamic_cast<const CLI::ConversionError*>(&e) != nullptr &&
      what.rfind("Could not convert: ", 0) == 0 && what.find(" = ") != std::string::npos) {
    // A number that passed check_numbers but does not fit the option's type.
    const size_t eq = what.find(" = ");
    return what.substr(19, eq - 19) + ": '" + what.substr(eq + 3) + "' is out of range" + help;
  }
  if (dynamic_cast<const CLI::RequiredError*>(&e) != nullptr) {
    // A missing argument, named as the help names it (COMMAND, not "command").
    for (const CLI::Option* opt : command->get_options()) {
      if (opt->get_positional() && what == opt->get_name() + " is required") {
        std::string name = opt->get_name();
        for (char& c : name) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
        return name + " is required" + help;
      }
    }
  }
  if (dynamic_cast<const CLI::ValidationError*>(&e) != nullptr) {
    const std::string range = plain_range_message(what);
    if (!range.empty()) return range + help;
  }
  if (dynamic_cast<const CLI::ArgumentMismatch*>(&e) != nullptr) {
    // "--minutes: 1 required FLOAT missing": the option needs a value.
    const size_t colon = what.find(": ");
    if (colon != std::string::npos && what.find(" missing") != std::string::npos) {
      return what.substr(0, colon) + ": expected a value" + help;
    }
  }
  return what + help;
}

}  // namespace cohex::cli
