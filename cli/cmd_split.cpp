// `cohex split`: the paper's train/val/test pair files from the authors' two datasets
// (make_splits.py, reproduced byte for byte).

#include <fmt/format.h>

#include <filesystem>
#include <memory>

#include "cli/commands.h"
#include "core/file_util.h"
#include "core/paths.h"
#include "data/split.h"

namespace cohex::cli {

namespace {

struct SplitFlags {
  data::SplitFilesOptions files;
  long long seed = 0;
  std::string unseen_tasks = "make salad,warm water,store egg";
};

}  // namespace

void add_split_command(CLI::App& app) {
  auto flags = std::make_shared<SplitFlags>();
  auto* sub = app.add_subcommand(
      "split",
      "Build the paper's premise/hypothesis pairs from a RoboFail and a CounterFactual dataset "
      "and split them as the authors did (stratified, seed 0): writes train.csv, val.csv, "
      "test.csv and run_info.json to --out");
  sub->add_option("--rf", flags->files.robofail_path,
                  "RoboFail dataset JSON (e.g. coexp:RoboFail_generated_w_SRL.json, the authors' "
                  "file); only records with a comment are used")
      ->required();
  sub->add_option("--cf", flags->files.counterfactual_path,
                  "CounterFactual dataset: a JSON array (e.g. coexp:CounterFactual_generated.json) "
                  "or `cohex datagen` JSON Lines")
      ->required();
  sub->add_option("--out", flags->files.out_dir,
                  "folder that receives the split files: created, or replaced when it holds a "
                  "previous split")
      ->required();
  add_force_flag(sub, &flags->files.force);
  sub->add_option("--seed", flags->seed, "random_state of both stratified splits (numpy seed)")
      ->capture_default_str()
      ->check(number_in_range(0LL, 4294967295LL));
  sub->add_option("--test-size", flags->files.split.test_size,
                  "fraction of the pairs that goes to test")
      ->capture_default_str()
      ->check(number_in_range(0.0, 1.0));
  sub->add_option("--val-size", flags->files.split.val_size,
                  "fraction of the remaining train pairs that goes to val")
      ->capture_default_str()
      ->check(number_in_range(0.0, 1.0));
  auto* types = sub->add_option("--unseen-task-types", flags->unseen_tasks,
                                "comma-separated RoboFail task types kept out of train/val and "
                                "appended to test (\"\" for none); recorded in run_info.json, "
                                "so that eval and experiment score Table IV on them")
                    ->capture_default_str();
  // --unseen-tasks: the older spelling, kept so that existing scripts still run; eval and train
  // name the same thing --unseen-task-types.
  add_deprecated_alias(sub, types, "--unseen-tasks", &flags->unseen_tasks);
  sub->callback([flags] {
    data::SplitFilesOptions options = flags->files;
    // coexp:NAME is the authors' data folder, as for eval, train and experiment.
    options.robofail_path = resolve_coexp_path(options.robofail_path, "--rf");
    options.counterfactual_path = resolve_coexp_path(options.counterfactual_path, "--cf");
    options.split.seed = static_cast<uint32_t>(flags->seed);
    options.pairs.unseen_task_types = data::parse_task_type_list(flags->unseen_tasks);
    std::string command = fmt::format(
        "cohex split --rf {} --cf {} --out {} --seed {} --test-size {} --val-size {} "
        "--unseen-task-types \"{}\"",
        options.robofail_path, options.counterfactual_path, options.out_dir, flags->seed,
        options.split.test_size, options.split.val_size, flags->unseen_tasks);
    data::PairSplit split = data::write_split_files(options, command);
    fmt::print("wrote {} ({} pairs), val.csv ({}), test.csv ({})\n",
               display_path(options.out_dir, "train.csv"), split.train.size(), split.val.size(),
               split.test.size());
  });
}

}  // namespace cohex::cli
