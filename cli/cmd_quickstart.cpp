// `cohex quickstart`: the whole pipeline on an embedded default (see pipeline/quickstart.h).

#include <cstdio>
#include <memory>

#include "cli/commands.h"
#include "pipeline/quickstart.h"

namespace cohex::cli {

void add_quickstart_command(CLI::App& app) {
  struct Flags {
    pipeline::QuickstartOptions options;
    int count = 0;
    int epochs = 0;
    int max_train_pairs = 0;
    bool no_paper_split = false;
  };
  auto flags = std::make_shared<Flags>();
  auto* sub = app.add_subcommand(
      "quickstart",
      "Generate counterfactual data, train a vocabulary and a small DeBERTa-v3-architecture "
      "model from scratch, and print Tables I-IV beside a majority-class baseline (and the same "
      "on the paper's split when the authors' data is found); no download needed");
  sub->add_option("--config", flags->options.config,
                  "quickstart config (default: configs/quickstart.json of the source tree)")
      ->check(CLI::ExistingFile);
  sub->add_option("--out", flags->options.out,
                  "output folder: created, or replaced when it holds a previous quickstart")
      ->capture_default_str();
  add_force_flag(sub, &flags->options.force);
  sub->add_option("--minutes", flags->options.minutes,
                  "time budget on 2 cores (default 10, the config's reference): scales the "
                  "generated data's size and the epochs on the paper's split linearly")
      ->check(positive_number());
  auto* count = sub->add_option("--count", flags->count,
                                "triplets to generate (overrides the budget's choice)")
                    ->check(positive_number());
  auto* epochs = sub->add_option("--epochs", flags->epochs,
                                 "epochs of every training (overrides the config and budget)")
                     ->check(positive_number());
  auto* max_train = sub->add_option("--max-train-pairs", flags->max_train_pairs,
                                    "train on a stratified sample of at most N pairs per data "
                                    "set (for CI-sized runs)")
                        ->check(positive_number());
  sub->add_flag("--no-paper-split", flags->no_paper_split,
                "do not train on the authors' split even when it is found");
  sub->callback([flags, count, epochs, max_train] {
    pipeline::QuickstartOptions o = flags->options;
    if (*count) o.count = flags->count;
    if (*epochs) o.epochs = flags->epochs;
    if (*max_train) o.max_train_pairs = flags->max_train_pairs;
    o.paper_split = !flags->no_paper_split;
    o.command = "cohex quickstart --out " + o.out;
    pipeline::QuickstartResult result = pipeline::run_quickstart(o);
    std::fputs(result.text.c_str(), stdout);
    std::fflush(stdout);
  });
}

}  // namespace cohex::cli
