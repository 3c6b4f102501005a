// `cohex bench`: training-step and inference timings of an architecture with random weights
// (train/bench.h).

#include <fmt/format.h>

#include <memory>
#include <string>

#include "cli/commands.h"
#include "train/bench.h"

namespace cohex::cli {

void add_bench_command(CLI::App& app) {
  struct Flags {
    train::BenchOptions options;
    bool json = false;
  };
  auto flags = std::make_shared<Flags>();
  std::string presets;
  for (const auto& p : train::bench_presets()) presets += (presets.empty() ? "" : ", ") + p;
  auto* sub = app.add_subcommand(
      "bench",
      "Time a training step (forward, label-smoothed loss, backward, clipping, AdamW) and an "
      "inference batch of an architecture with random weights; report GFLOP/s beside the "
      "machine's fp32 GEMM rate and the peak resident memory");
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
  sub->add_flag("--bf16", flags->options.bf16, "bf16 autocast of the matmuls (not yet available)");
  sub->add_flag("--json", flags->json, "print one JSON object instead of a summary");
  sub->callback([flags] {
    train::BenchResult r = train::run_bench(flags->options);
    if (flags->json) {
      fmt::print("{}\n", r.to_json().dump());
    } else {
      fmt::print("{}", train::format_bench(r));
    }
  });
}

}  // namespace cohex::cli
