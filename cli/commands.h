#pragma once
// One function per `cohex` subcommand. Each lives in its own cli/cmd_<name>.cpp, parses its
// flags into the library's option struct and calls the library; no logic lives in cli/.

#include <CLI/CLI.hpp>
#include <cstdio>
#include <string>
#include <vector>

namespace cohex::model {
struct TextPair;      // model/pair_io.h
enum class Quantize;  // model/quantize.h
}  // namespace cohex::model

namespace cohex::cli {

/// The whole command line (cli/main.cpp): parses argv, runs the subcommand and returns the
/// process's exit status (0, kExitUserError for bad input, 1 for an internal error, or an
/// interrupted run's code). It may re-execute the process once (OpenMP's wait policy).
int run_command_line(int argc, char** argv);

// Each add_* registers a subcommand on `app` with its --help text and a callback.
void add_eval_command(CLI::App& app);
void add_tokenize_command(CLI::App& app);          // cli/cmd_tokenize.cpp
void add_predict_command(CLI::App& app);           // cli/cmd_predict.cpp
void add_split_command(CLI::App& app);             // cli/cmd_split.cpp
void add_data_command(CLI::App& app);              // cli/cmd_data.cpp
void add_datagen_command(CLI::App& app);           // cli/cmd_datagen.cpp
void add_rules_command(CLI::App& app);             // cli/cmd_rules.cpp
void add_explain_command(CLI::App& app);           // cli/cmd_explain.cpp
void add_serve_command(CLI::App& app);             // cli/cmd_serve.cpp
void add_vocab_command(CLI::App& app);             // cli/cmd_vocab.cpp
void add_pretrain_command(CLI::App& app);          // cli/cmd_pretrain.cpp
void add_train_command(CLI::App& app);             // cli/cmd_train.cpp
void add_export_command(CLI::App& app);            // cli/cmd_export.cpp
void add_experiment_command(CLI::App& app);        // cli/cmd_experiment.cpp
void add_recipe_command(CLI::App& app);            // cli/cmd_recipe.cpp
void add_quickstart_command(CLI::App& app);        // cli/cmd_quickstart.cpp
void add_bench_command(CLI::App& app);             // cli/cmd_bench.cpp
void add_report_command(CLI::App& app);            // cli/cmd_report.cpp
void add_launch_command(CLI::App& app);            // cli/cmd_launch.cpp
void add_config_reference_command(CLI::App& app);  // cli/cmd_config_reference.cpp

/// `--force` of every command that writes a folder (the output-folder rule of
/// core/output_dir.h): take a folder that is not a previous output of the command. `folder`
/// names the option or key that gives the folder, for the help text. Defined in cli/main.cpp.
CLI::Option* add_force_flag(CLI::App* sub, bool* force, const char* folder = "--out");

/// `--quantize none|int8` of the commands that run a trained model for inference (predict,
/// explain, eval, bench): int8 dynamic quantization of the Linear layers (model/quantize.h).
/// Defined in cli/cmd_predict.cpp.
CLI::Option* add_quantize_option(CLI::App* sub, model::Quantize* quantize);

/// The old spelling of an option (one thing has one name across commands; the old one still
/// works so that existing scripts run): `old_name` sets the same
/// `variable` as `option`, excludes it, and warns on stderr naming the new spelling when used.
template <typename T>
CLI::Option* add_deprecated_alias(CLI::App* sub,
                                  CLI::Option* option,
                                  const std::string& old_name,
                                  T* variable) {
  const std::string command = sub->get_name();
  const std::string new_name = option->get_name();
  CLI::Option* old = sub->add_option(old_name, *variable, "deprecated spelling of " + new_name)
                         ->each([command, old_name, new_name](const std::string&) {
                           std::fprintf(stderr, "cohex %s: warning: %s is deprecated; use %s\n",
                                        command.c_str(), old_name.c_str(), new_name.c_str());
                         });
  option->excludes(old);
  old->excludes(option);
  return old;
}

/// Checks of numeric options, in place of CLI::PositiveNumber, CLI::NonNegativeNumber and
/// CLI::Range, whose messages print the limits of double: "must be > 0, got '0'". (That the
/// value is a number at all is checked for every numeric option: check_numbers, cli/help.h.)
/// Defined in cli/flag_errors.cpp.
CLI::Validator positive_number();
CLI::Validator non_negative_number();
CLI::Validator number_in_range(double low, double high);

/// A --seeds value: comma-separated integers. UserError otherwise.
std::vector<long long> parse_seeds(const std::string& text);

/// The pairs of `--data` for predict and tokenize, by content: a datagen triplets file through
/// datagen's pairs reader, any other kind through model::read_pair_rows (which refuses what
/// holds no pairs by its kind). Defined in cli/cmd_predict.cpp.
std::vector<model::TextPair> read_pair_input(const std::string& path);

}  // namespace cohex::cli
