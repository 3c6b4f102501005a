// `cohex export`: a trained model as a Hugging Face folder (train/export.h).

#include <fmt/format.h>

#include <memory>
#include <string>

#include "cli/commands.h"
#include "core/file_util.h"
#include "train/export.h"

namespace cohex::cli {

namespace {
struct ExportCommandOptions {
  std::string checkpoint;               // the model folder to read
  std::string out;                      // the folder to write
  bool force = false;                   // replace `out` even when it is not a previous export
  std::string format = "both";          // safetensors, bin, both, onnx, onnx-fp16
  std::string max_shard_size = "10GB";  // Transformers 4.27's default
  bool onnx_external_data = false;      // ONNX weights in model.onnx_data
};
}  // namespace

void add_export_command(CLI::App& app) {
  auto opts = std::make_shared<ExportCommandOptions>();
  auto* sub = app.add_subcommand(
      "export",
      "Write a trained model as a Hugging Face folder (config.json with architectures and "
      "id2label/label2id, model.safetensors and/or pytorch_model.bin, tokenizer files) that "
      "Transformers' AutoModelForSequenceClassification.from_pretrained loads");
  sub->add_option("--checkpoint", opts->checkpoint,
                  "model folder to export: a checkpoint-<step>/, best/ or final/ folder, or a "
                  "training output_dir (its best/ is taken)")
      ->required();
  sub->add_option("--out", opts->out,
                  "folder to write: created, or replaced when it holds a previous export")
      ->required();
  sub->add_option("--format", opts->format,
                  "weight files: safetensors (model.safetensors), bin (pytorch_model.bin, which "
                  "Transformers 4.2x loads without the safetensors package), both, or onnx / "
                  "onnx-fp16 (model.onnx for ONNX Runtime; docs/export-onnx.md)")
      ->capture_default_str();
  sub->add_option("--max-shard-size", opts->max_shard_size,
                  "shard the weights above this size, as save_pretrained does (e.g. 2GB, "
                  "500MB, 1GiB; a bare number is bytes)")
      ->capture_default_str();
  sub->add_flag("--onnx-external-data", opts->onnx_external_data,
                "with --format onnx / onnx-fp16: the weights in model.onnx_data beside "
                "model.onnx (ONNX's external data), as Optimum writes large models; chosen "
                "without the flag for weights over 2 GB, which one ONNX file cannot hold");
  add_force_flag(sub, &opts->force);
  sub->callback([opts] {
    train::ExportOptions options;
    options.format = model::parse_weights_format(opts->format);
    options.max_shard_bytes = model::parse_shard_size(opts->max_shard_size);
    options.force = opts->force;
    options.onnx_external_data = opts->onnx_external_data;
    if (options.onnx_external_data && options.format != model::WeightsFormat::kOnnx &&
        options.format != model::WeightsFormat::kOnnxFp16) {
      throw UserError("--onnx-external-data: expected --format onnx or onnx-fp16, got --format " +
                      opts->format);
    }
    train::ExportResult r = train::export_model(opts->checkpoint, opts->out, options);
    fmt::print("exported {} to {}\n", display_path(r.source), display_path(r.out));
  });
}

}  // namespace cohex::cli
