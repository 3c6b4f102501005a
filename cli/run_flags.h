#pragma once
// The flags `cohex train` and `cohex pretrain` share (both run the one training loop,
// train/loop.h). Defined in cli/run_flags.cpp.

#include <CLI/CLI.hpp>
#include <string>
#include <vector>

#include "train/loop.h"

namespace cohex::cli {

/// The flags of the commands that run the training loop (train, pretrain).
struct RunFlags {
  std::string config;                  // --config: the config file
  std::vector<std::string> overrides;  // --set key=value, in order
  bool resume = false;                 // --resume: continue from the newest checkpoint
  bool force = false;                  // --force: take an output_dir holding other files
};

/// Adds --config (required, described by `config_help`), --set, --resume and --force to `sub`.
void add_run_flags(CLI::App* sub, RunFlags* flags, const std::string& config_help);

/// How the loop starts for these flags: resume, force, and the command line `cohex <command>
/// --config ...` as run_info.json records it.
train::RunOptions run_options(const std::string& command, const RunFlags& flags);

/// `word` as one shell word: unchanged when it holds only letters, digits and `_-./:=,+@%`,
/// else in single quotes (so that a recorded command line can be pasted back to continue a run).
std::string shell_word(const std::string& word);

}  // namespace cohex::cli
