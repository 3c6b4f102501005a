#pragma once
// `cohex bench`: time a training step and an inference batch of an architecture with
// random weights (no download), count the model's matmul FLOPs, and compare with the machine's
// fp32 GEMM rate.

#include <string>

#include "core/json_fields.h"
#include "model/quantize.h"

namespace cohex::train {

/// What to benchmark.
struct BenchOptions {
  std::string arch = "deberta-v3-base";  // a preset (bench_presets()) or "" when config is set
  std::string config;                    // a config.json to benchmark instead of a preset
  int batch = 8;                         // examples per batch
  int seq = 128;                         // tokens per example (every example this long)
  int steps = 3;                         // timed steps per mode, after one warm-up step
  std::string mode = "both";             // "train", "infer" or "both"
  bool bf16 = false;                     // bf16 autocast of the matmuls (model/autocast.h)
  model::Quantize quantize = model::Quantize::kNone;  // int8 Linear layers (inference only)
};

/// The measurements. Times are medians over `steps` timed steps; 0 when the mode was not run.
struct BenchResult {
  std::string arch;
  int batch = 0;
  int seq = 0;
  int threads = 0;                // LibTorch intra-op threads
  bool bf16 = false;              // whether the matmuls ran under bf16 autocast
  std::string quantize = "none";  // "int8": the Linear layers ran int8 (model/quantize.h)
  std::string qengine;            // the quantized engine of an int8 run ("" otherwise)
  double train_step_s = 0.0;      // forward + label-smoothed loss + backward + clip + AdamW
  double infer_batch_s = 0.0;     // forward under NoGradGuard in eval()
  double tokens_per_s = 0.0;      // batch·seq / train_step_s (or / infer_batch_s for infer only)
  double forward_gflop = 0.0;     // matmul GFLOP of one forward pass (see count_forward_flops)
  double gflops = 0.0;            // achieved GFLOP/s of the training step (3× forward FLOPs)
  double infer_gflops = 0.0;      // achieved GFLOP/s of the inference batch
  double gemm_gflops = 0.0;       // the machine's fp32 2048×2048 matmul rate, same threads
  double peak_rss_mb = 0.0;       // the process's peak resident memory (getrusage)
  std::string openblas_coretype;  // $OPENBLAS_CORETYPE as run ("" = OpenBLAS's detection)
  std::string omp_wait_policy;    // $OMP_WAIT_POLICY as run (`cohex` sets PASSIVE; "" = spin)
  std::string openblas_thread_timeout;  // $OPENBLAS_THREAD_TIMEOUT as run (`cohex` sets 20)

  OrderedJson to_json() const;
};

/// The preset names: deberta-v3-base, deberta-v3-xsmall, bert-base, roberta-large, tiny.
std::vector<std::string> bench_presets();

/// The config.json of a preset (the released checkpoints' shapes, 3 labels); UserError for an
/// unknown name, listing the presets.
Json bench_preset_config(const std::string& name);

/// The model config of `options` (a preset or its --config file) with a 3-way NLI head when it
/// names none; `source` receives what to name in messages.
Json bench_model_config(const BenchOptions& options, std::string* source);

/// Matmul FLOPs (2 per multiply-add) of one forward pass of `config` on a [batch, seq] batch:
/// per layer the Q, K, V and output projections (4·2·T·H²), the feed-forward (2·2·T·H·I) and the
/// attention products (2·2·T·S·H for scores and context); DeBERTa adds its relative terms: the
/// projections of the 2k relative positions used (c2p, p2c; 2·2·2k·H² with a shared key, done
/// once per layer) and the c2p and p2c score products (2·2·T·2k·H each, k = the span the
/// reference computes). Embedding lookups, softmax, LayerNorm and the head are not counted.
double count_forward_flops(const Json& config, int batch, int seq);

/// A result with what describes the run filled in (arch, batch, seq, threads, bf16,
/// openblas_coretype, omp_wait_policy, openblas_thread_timeout) and no measurements yet.
BenchResult describe_bench_run(const BenchOptions& options);

/// UserError when options.quantize is kInt8 with bf16, or with a training measurement (`trains`):
/// int8 layers have no gradient, and they take float32 activations.
void check_quantize_options(const BenchOptions& options, bool trains);

/// "fp32", "bf16 autocast" or "int8 dynamic (ENGINE)": how a run's matmuls ran.
std::string precision_name(const BenchResult& result);

/// The process's peak resident memory so far in MB (getrusage ru_maxrss).
double process_peak_rss_mb();

/// Runs the benchmark (prints progress to stderr).
BenchResult run_bench(const BenchOptions& options);

/// A human-readable summary of `result`.
std::string format_bench(const BenchResult& result);

}  // namespace cohex::train
