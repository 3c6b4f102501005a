// `cohex config-reference`: every key of the training and pre-training configs with its type,
// default and meaning, from the same field tables that parse and serialise them
// (train/option_table.h); docs/config-reference.md is this command's output.

#include <fmt/format.h>

#include <memory>
#include <string>

#include "cli/commands.h"
#include "train/option_table.h"
#include "train/options.h"
#include "train/pretrain_options.h"

namespace cohex::cli {

void add_config_reference_command(CLI::App& app) {
  auto kind = std::make_shared<std::string>("all");
  auto* sub = app.add_subcommand(
      "config-reference",
      "Print every key of the training (`cohex train`) and pre-training (`cohex pretrain`) "
      "configs with its type, default and meaning, as Markdown tables");
  sub->add_option("KIND", *kind, "train, pretrain or all (default all)")
      ->check(CLI::IsMember({"train", "pretrain", "all"}));
  sub->callback([kind] {
    if (*kind != "pretrain") {
      fmt::print("## Training configs (`cohex train`)\n\n{}",
                 train::config_reference_markdown(train::train_config_reference()));
    }
    if (*kind != "train") {
      fmt::print("## Pre-training configs (`cohex pretrain`)\n\n{}",
                 train::config_reference_markdown(train::pretrain_config_reference()));
    }
  });
}

}  // namespace cohex::cli
