// `cohex export`: a trained model as a Hugging Face folder (train/export.h).

#include <fmt/format.h>

#include <memory>
#include <string>

#include "cli/commands.h"
#include "train/export.h"

namespace cohex::cli {

namespace {
struct ExportCommandOptions {
  std::string checkpoint;  // the model folder to read
  std::string out;         // the folder to write
  bool force = false;      // replace `out` even when it is not a previous export
};
}  // namespace

void add_export_command(CLI::App& app) {
  auto opts = std::make_shared<ExportCommandOptions>();
  auto* sub = app.add_subcommand(
      "export",
      "Write a trained model as a Hugging Face folder (config.json with architectures and "
      "id2label/label2id, model.safetensors, tokenizer files) that Transformers' "
      "AutoModelForSequenceClassification.from_pretrained loads");
  sub->add_option("--checkpoint", opts->checkpoint,
                  "model folder to export: a checkpoint-<step>/, best/ or final/ folder, or a "
                  "training output_dir (its best/ is taken)")
      ->required();
  sub->add_option("--out", opts->out,
                  "folder to write: created, or replaced when it holds a previous export")
      ->required();
  add_force_flag(sub, &opts->force);
  sub->callback([opts] {
    train::ExportResult r = train::export_model(opts->checkpoint, opts->out, opts->force);
    fmt::print("exported {} to {}\n", r.source.string(), r.out.string());
  });
}

}  // namespace cohex::cli
