// The flags `cohex train` and `cohex pretrain` share (both run the one training loop), and
// the --seeds list of experiment and recipe.

#include "cli/run_flags.h"

#include <exception>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "cli/commands.h"
#include "core/error.h"

namespace cohex::cli {

void add_run_flags(CLI::App* sub, RunFlags* flags, const std::string& config_help) {
  sub->add_option("--config", flags->config, config_help)->required();
  sub->add_option("--set", flags->overrides,
                  "override one config value, e.g. --set train.epochs=1 (repeatable; the value "
                  "is parsed as JSON when it parses, else taken as a string)")
      ->option_text("KEY=VALUE");
  sub->add_flag("--resume", flags->resume,
                "continue the run in output_dir from its newest complete checkpoint (same "
                "weights, bit for bit, as an uninterrupted run)");
  add_force_flag(sub, &flags->force, "output_dir");
}

train::RunOptions run_options(const std::string& command, const RunFlags& flags) {
  train::RunOptions run;
  run.resume = flags.resume;
  run.force = flags.force;
  run.command = "cohex " + command + " --config " + flags.config;
  for (const auto& o : flags.overrides) run.command += " --set " + o;
  if (flags.resume) run.command += " --resume";
  if (flags.force) run.command += " --force";
  return run;
}

std::string shell_word(const std::string& word) {
  const bool plain = !word.empty() && word.find_first_not_of(
                                          "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ"
                                          "0123456789_-./:=,+@%") == std::string::npos;
  if (plain) return word;
  std::string quoted = "'";
  for (char c : word) quoted += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return quoted + "'";
}

std::vector<long long> parse_seeds(const std::string& text) {
  std::vector<long long> seeds;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    try {
      size_t used = 0;
      seeds.push_back(std::stoll(item, &used));
      if (used != item.size()) throw std::invalid_argument(item);
    } catch (const std::exception&) {
      throw UserError("--seeds: expected comma-separated integers, got \"" + text + "\"");
    }
  }
  return seeds;
}

}  // namespace cohex::cli
