// `cohex data`: inspect datasets and split files.

#include <fmt/format.h>

#include <memory>

#include "cli/commands.h"
#include "data/dataset.h"
#include "data/stats.h"
#include "generator/family_compare.h"
#include "generator/fidelity.h"
#include "generator/scale.h"

namespace cohex::cli {

namespace {

struct StatsFlags {
  std::string path;
  bool json = false;
  std::string compare;  // a JSON dataset to compare failure families with
};

struct CompareFlags {
  std::string reference;  // the reference JSON dataset (the authors' CounterFactual file)
  std::string generated;  // the generated JSON dataset
  bool json = false;
};

}  // namespace

void add_data_command(CLI::App& app) {
  auto* data = app.add_subcommand("data", "Inspect datasets (JSON triplets) and split TSV files");
  data->require_subcommand(1);
  auto flags = std::make_shared<StatsFlags>();
  auto* stats = data->add_subcommand(
      "stats",
      "Count records per label, task type and premise type (for a JSON dataset also the pair "
      "labels of each record and the generator's failure families)");
  stats
      ->add_option("FILE", flags->path,
                   "by content: triplets (a JSON array or datagen JSON Lines), a split TSV "
                   "(train.csv, ...), pairs JSON Lines or a generator config "
                   "(configs/datagen/*.json: the distinct space per task and family)")
      ->required();
  stats->add_flag("--json", flags->json, "print the counts as JSON instead of aligned text");
  stats->add_option("--compare", flags->compare,
                    "a second JSON dataset (e.g. the authors' CounterFactual_generated.json): "
                    "print both files' failure-family and label counts side by side");
  stats->callback([flags] {
    if (generator::is_generator_config_file(flags->path)) {
      // A generator config (configs/datagen/*.json): the distinct space per task and family.
      generator::SpaceEstimate e = generator::config_space(flags->path);
      fmt::print("{}", flags->json ? generator::format_space_json(e, flags->path)
                                   : generator::format_space_text(e, flags->path));
      return;
    }
    data::DatasetStats s = data::file_stats(flags->path);
    if (!flags->compare.empty()) generator::add_family_comparison(&s, flags->path, flags->compare);
    fmt::print("{}", flags->json ? data::format_stats_json(s) : data::format_stats_text(s));
  });

  auto cmp = std::make_shared<CompareFlags>();
  auto* compare = data->add_subcommand(
      "compare",
      "Generator fidelity: per failure family, the share of the reference's "
      "explanation, plan-step and observation sentences whose skeleton (objects, tasks and "
      "actions as slots) the generated dataset has, and both files' pair labels side by side");
  compare->add_option("GENERATED", cmp->generated, "the generated JSON dataset (cohex datagen)")
      ->required();
  compare
      ->add_option("--reference", cmp->reference,
                   "the reference JSON dataset, e.g. ../shared/coexp/CounterFactual_generated.json")
      ->required();
  compare->add_flag("--json", cmp->json, "print the coverage as JSON");
  compare->callback([cmp] {
    generator::FidelityReport r = generator::compare_datasets(
        data::read_triplets_any(cmp->reference, "--reference"),
        data::read_triplets_any(cmp->generated, "GENERATED"), cmp->reference, cmp->generated);
    fmt::print("{}",
               cmp->json ? generator::format_fidelity_json(r) : generator::format_fidelity_text(r));
  });
}

}  // namespace cohex::cli
