// `cohex bench`: training-step and inference timings of an architecture with random weights
// (train/bench.h), or real epochs and inference passes over split files (train/bench_data.h).

#include <fmt/format.h>

#include <memory>
#include <string>

#include "cli/commands.h"
#include "core/paths.h"
#include "train/bench.h"
#include "train/bench_data.h"

namespace cohex::cli {

void add_bench_command(CLI::App& app) {
  struct Flags {
    train::BenchOptions options;
    train::DataBenchOptions data;
    bool json = false;
  };
  auto flags = std::make_shared<Flags>();
  std::string presets;
  for (const auto& p : train::bench_presets()) presets += (presets.empty() ? "" : ", ") + p;
  auto* sub = app.add_subcommand(
      "bench",
      "Time a training step (forward, label-smoothed loss, backward, clipping, AdamW) and an "
      "inference batch of an architecture with random weights; report GFLOP/s beside the "
      "machine's fp32 GEMM rate and the peak resident memory. With --data/--infer-data: time "
      "real training epochs (tokenisation included) under the authors' padding to the dataset's "
      "longest pair and under per-batch and length-bucketed padding, and inference one pair at a "
      "time versus batched");
  auto* arch = sub->add_option("--arch", flags->options.arch, "architecture preset: " + presets)
                   ->capture_default_str();
  sub->add_option("--config", flags->options.config,
                  "a config.json to benchmark instead of a preset")
      ->excludes(arch);
  sub->add_option("--batch", flags->options.batch, "examples per batch")->capture_default_str();
  sub->add_option("--seq", flags->options.seq, "tokens per example")->capture_default_str();
  sub->add_option("--steps", flags->options.steps, "timed steps per mode (after one warm-up)")
      ->capture_default_str();
  sub->add_option("--mode", flags->options.mode, "train, infer or both")->capture_default_str();
  sub->add_flag("--bf16", flags->options.bf16,
                "bf16 autocast of the matmuls (parameters, softmax and loss stay float32)");
  add_quantize_option(sub, &flags->options.quantize);
  sub->add_option("--data", flags->data.train,
                  "a split TSV (e.g. the paper's train.csv) to time training epochs on");
  sub->add_option("--infer-data", flags->data.infer,
                  "a split TSV (e.g. the paper's test.csv) to time inference over");
  sub->add_option("--tokenizer", flags->data.tokenizer,
                  "Hugging Face folder with the tokenizer files (with --data/--infer-data)");
  sub->add_option(
         "--padding", flags->data.paddings,
         "training padding policies to time, comma-separated: global (every batch padded "
         "to the dataset's longest pair, as the authors' script), batch (each batch to its "
         "longest), bucket (length-grouped batches, Hugging Face's group_by_length)")
      ->delimiter(',')
      // Written out rather than captured: CLI11 renders a vector's default by operator<< where
      // one is visible (LibTorch's headers declare one), so the captured text depended on which
      // translation unit's copy of the template the linker kept.
      ->default_str(fmt::format("{}", fmt::join(flags->data.paddings, ",")));
  sub->add_option("--global-length", flags->data.global_length,
                  "tokens of global padding (0 = the longest pair of every file given, i.e. the "
                  "whole dataset, as the authors padded)")
      ->capture_default_str();
  sub->add_option("--epochs", flags->data.epochs, "training epochs per padding policy")
      ->capture_default_str();
  sub->add_option("--infer-batch", flags->data.infer_batch, "pairs per batched inference pass")
      ->capture_default_str();
  sub->add_option("--max-length", flags->data.max_length,
                  "truncate each pair to this many tokens, special tokens included")
      ->capture_default_str();
  sub->add_flag("--json", flags->json, "print one JSON object instead of a summary");
  sub->callback([flags] {
    if (!flags->data.train.empty() || !flags->data.infer.empty()) {
      // Split files as every command names them: coexp:preprocessed/train.csv is the authors'.
      if (!flags->data.train.empty()) {
        flags->data.train = resolve_coexp_path(flags->data.train, "--data");
      }
      if (!flags->data.infer.empty()) {
        flags->data.infer = resolve_coexp_path(flags->data.infer, "--infer-data");
      }
      train::DataBenchResult r = train::run_data_bench(flags->options, flags->data);
      fmt::print("{}", flags->json ? r.to_json().dump() + "\n" : train::format_data_bench(r));
      return;
    }
    train::BenchResult r = train::run_bench(flags->options);
    if (flags->json) {
      fmt::print("{}\n", r.to_json().dump());
    } else {
      fmt::print("{}", train::format_bench(r));
    }
  });
}

}  // namespace cohex::cli
