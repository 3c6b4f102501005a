// The help layout of every cohex command (see cli/help.h).

#include "cli/help.h"

#include <algorithm>
#include <cctype>
#include <sstream>
#include <string>
#include <vector>

#include "core/strings.h"

namespace cohex::cli {

namespace {

// `text` word-wrapped into lines of at most `width` bytes (a word longer than that stands alone);
// each line break of `text` starts a new line.
std::vector<std::string> wrap(const std::string& text, size_t width) {
  std::vector<std::string> lines;
  std::istringstream paragraphs(text);
  std::string paragraph;
  while (std::getline(paragraphs, paragraph)) {
    std::istringstream words(paragraph);
    std::string word;
    std::string line;
    while (words >> word) {
      if (!line.empty() && line.size() + 1 + word.size() > width) {
        lines.push_back(line);
        line.clear();
      }
      line += (line.empty() ? "" : " ") + word;
    }
    lines.push_back(line);
  }
  return lines;
}

std::string wrapped(const std::string& text) {
  std::string out;
  for (const std::string& line : wrap(text, HelpFormatter::kWidth)) out += line + "\n";
  return out;
}

// "  LEFT  RIGHT..." with RIGHT wrapped at column `column`; a LEFT too wide for its column gets
// a line of its own.
std::string two_columns(const std::string& left, const std::string& right, size_t column) {
  std::string out = "  " + left;
  const std::vector<std::string> lines = wrap(right, HelpFormatter::kWidth - column);
  if (out.size() + 2 > column) {
    out += "\n";
    if (!right.empty()) out += std::string(column, ' ');
  } else {
    out += std::string(column - out.size(), ' ');
  }
  for (size_t i = 0; i < lines.size(); ++i) {
    if (i > 0) out += "\n" + std::string(column, ' ');
    out += lines[i];
  }
  // No trailing blanks (an option without a description).
  out.erase(out.find_last_not_of(' ') + 1);
  return out + "\n";
}

std::string upper(std::string s) {
  for (char& c : s)
    c = c == '-' ? '_' : static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return s;
}

bool mentions_default(const std::string& text) {
  return lower(text).find("default") != std::string::npos;
}

// The type CLI11 gives the option's values: INT, UINT, FLOAT, TEXT, ... (its validators' names,
// which follow a ':', left out).
std::string base_type(const CLI::Option* opt) {
  const std::string type = opt->get_type_name();
  return type.substr(0, type.find(':'));
}

bool is_flag(const CLI::Option* opt) { return opt->get_expected_max() == 0; }

// The value an option takes, as its help line shows it: "" for a flag; else N, X, or the last
// word of its name in capitals (--config CONFIG, --exclude-task-types TYPES).
std::string placeholder(const CLI::Option* opt) {
  if (!opt->get_option_text().empty()) return opt->get_option_text();
  if (is_flag(opt)) return "";
  const std::string type = base_type(opt);
  if (type == "INT" || type == "UINT") return "N";
  if (type == "FLOAT") return "X";
  const std::string name = opt->get_lnames().empty() ? opt->get_name() : opt->get_lnames().front();
  return upper(name.substr(name.find_last_of('-') + 1));
}

std::string option_names(const CLI::Option* opt) {
  std::string names;
  for (const std::string& s : opt->get_snames()) names += (names.empty() ? "-" : ", -") + s;
  for (const std::string& l : opt->get_lnames()) names += (names.empty() ? "--" : ", --") + l;
  const std::string value = placeholder(opt);
  return value.empty() ? names : names + " " + value;
}

std::string positional_name(const CLI::Option* opt) {
  std::string name = upper(opt->get_name(true, false));
  if (opt->get_expected_max() >= CLI::detail::expected_max_vector_size) name += "...";
  return name;
}

std::string option_description(const CLI::Option* opt) {
  std::string desc = opt->get_description();
  if (opt->get_required()) desc += " (required)";
  std::string value = is_flag(opt) ? "" : opt->get_default_str();
  if (value.size() >= 2 && value.front() == '[' && value.back() == ']') {
    value = value.substr(1, value.size() - 2);  // a list's default
  }
  if (!value.empty() && !mentions_default(desc)) desc += " (default: " + value + ")";
  return desc;
}

// Each option of `options` on its own line (or lines), under `heading`.
std::string option_block(const std::string& heading,
                         const std::vector<const CLI::Option*>& options,
                         bool positional) {
  if (options.empty()) return "";
  std::vector<std::string> names;
  size_t widest = 0;
  for (const CLI::Option* opt : options) {
    names.push_back(positional ? positional_name(opt) : option_names(opt));
    widest = std::max(widest, names.back().size());
  }
  const size_t column = std::min<size_t>(widest + 4, 32);
  std::string out = "\n" + heading + ":\n";
  for (size_t i = 0; i < options.size(); ++i) {
    out += two_columns(names[i], option_description(options[i]), column);
  }
  return out;
}

std::string usage_line(const CLI::App* app) {
  std::string usage = "Usage: " + command_path(app);
  if (!app->get_options([](const CLI::Option* o) { return o->nonpositional(); }).empty()) {
    usage += " [OPTIONS]";
  }
  for (const CLI::Option* opt :
       app->get_options([](const CLI::Option* o) { return o->get_positional(); })) {
    usage += " " + (opt->get_required() ? positional_name(opt) : "[" + positional_name(opt) + "]");
  }
  if (!app->get_subcommands({}).empty()) usage += " COMMAND";
  return "\n" + usage + "\n";
}

// A subcommand's help names the options of cohex itself that it accepts too (fallthrough):
// "--threads N and -q/--quiet".
std::string global_options_note(const CLI::App* app) {
  const CLI::App* root = app;
  while (root->get_parent() != nullptr) root = root->get_parent();
  if (root == app) return "";
  std::vector<std::string> options;
  for (const CLI::Option* opt : root->get_options([root](const CLI::Option* o) {
         return o->nonpositional() && o != root->get_help_ptr() && o != root->get_version_ptr();
       })) {
    std::string names = option_names(opt);
    for (size_t at = names.find(", "); at != std::string::npos; at = names.find(", ")) {
      names.replace(at, 2, "/");
    }
    options.push_back(names);
  }
  if (options.empty()) return "";
  std::string list;
  for (size_t i = 0; i < options.size(); ++i) {
    list += (i == 0 ? "" : i + 1 == options.size() ? " and " : ", ") + options[i];
  }
  return "\n" + wrapped("Global options, before or after the command: " + list + " (see `" +
                        command_path(root) + " --help`).");
}

}  // namespace

std::string command_path(const CLI::App* app) {
  if (app->get_parent() == nullptr) return "cohex";
  return command_path(app->get_parent()) + " " + app->get_name();
}

void HelpFormatter::set_summary(const std::string& command, const std::string& summary) {
  summaries_[command] = summary;
}

std::string HelpFormatter::summary_of(const CLI::App* sub, size_t width) const {
  const std::string path = command_path(sub);
  auto it = summaries_.find(path.substr(path.find(' ') + 1));
  if (it != summaries_.end()) return it->second;
  // The description's first sentence, cut to the line.
  const std::string desc = sub->get_description();
  const std::vector<std::string> lines = wrap(desc.substr(0, desc.find(". ")), width);
  return lines.empty() ? "" : lines.front();
}

std::string HelpFormatter::make_subcommand_list(const CLI::App* app) const {
  const std::vector<const CLI::App*> subs = app->get_subcommands({});
  std::vector<std::string> groups;
  size_t widest = 0;
  for (const CLI::App* sub : subs) {
    if (std::find(groups.begin(), groups.end(), sub->get_group()) == groups.end()) {
      groups.push_back(sub->get_group());
    }
    widest = std::max(widest, sub->get_name().size());
  }
  std::string out;
  for (const std::string& group : groups) {
    out += "\n" + (group == "Subcommands" ? std::string("Commands") : group) + ":\n";
    for (const CLI::App* sub : subs) {
      if (sub->get_group() != group) continue;
      out += two_columns(sub->get_name(), summary_of(sub, kWidth - widest - 4), widest + 4);
    }
  }
  return out;
}

std::string HelpFormatter::make_help(const CLI::App* app,
                                     std::string /*name*/,
                                     CLI::AppFormatMode /*mode*/) const {
  std::string out = wrapped(app->get_description());
  out += usage_line(app);
  out += option_block("Arguments", app->get_options([](const CLI::Option* o) {
    return o->get_positional() && !o->get_group().empty();
  }),
                      /*positional=*/true);
  const bool root = app->get_parent() == nullptr;
  if (root) out += make_subcommand_list(app);
  for (const std::string& group : app->get_groups()) {
    if (group.empty()) continue;  // hidden options
    out += option_block(group, app->get_options([&](const CLI::Option* o) {
      return o->get_group() == group && o->nonpositional() && o != app->get_help_all_ptr();
    }),
                        /*positional=*/false);
  }
  if (!root) out += make_subcommand_list(app);
  out += global_options_note(app);
  if (!app->get_footer().empty()) out += "\n" + wrapped(app->get_footer());
  return out;
}

}  // namespace cohex::cli
