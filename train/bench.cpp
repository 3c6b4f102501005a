#include "train/bench.h"

#include <fmt/format.h>
#include <sys/resource.h>
#include <torch/torch.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <optional>

#include "core/error.h"
#include "model/auto.h"
#include "model/autocast.h"
#include "model/runtime.h"
#include "train/optimizer.h"
#include "train/option_table.h"

namespace cohex::train {

namespace {

using Clock = std::chrono::steady_clock;

const Json kNliLabels = {{"0", "entailment"}, {"1", "neutral"}, {"2", "contradiction"}};

// A DeBERTa-v3 config.json as released (microsoft/deberta-v3-*), with the given sizes.
Json deberta_v3(int hidden, int layers, int heads, int intermediate, int vocab) {
  return {{"model_type", "deberta-v2"},
          {"hidden_size", hidden},
          {"num_hidden_layers", layers},
          {"num_attention_heads", heads},
          {"intermediate_size", intermediate},
          {"hidden_act", "gelu"},
          {"hidden_dropout_prob", 0.1},
          {"attention_probs_dropout_prob", 0.1},
          {"max_position_embeddings", 512},
          {"type_vocab_size", 0},
          {"initializer_range", 0.02},
          {"layer_norm_eps", 1e-7},
          {"relative_attention", true},
          {"max_relative_positions", -1},
          {"position_buckets", 256},
          {"norm_rel_ebd", "layer_norm"},
          {"share_att_key", true},
          {"pos_att_type", "p2c|c2p"},
          {"position_biased_input", false},
          {"pad_token_id", 0},
          {"pooler_hidden_size", hidden},
          {"pooler_dropout", 0},
          {"pooler_hidden_act", "gelu"},
          {"vocab_size", vocab},
          {"id2label", kNliLabels}};
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// Median seconds of `steps` calls of `fn` after one warm-up call.
template <typename Fn>
double time_steps(int steps, const std::string& what, Fn fn) {
  fn();
  std::vector<double> times;
  for (int i = 0; i < steps; ++i) {
    const auto start = Clock::now();
    fn();
    times.push_back(std::chrono::duration<double>(Clock::now() - start).count());
    fmt::print(stderr, "bench: {} {}/{}: {:.3f} s\n", what, i + 1, steps, times.back());
  }
  return median(times);
}

// fp32 GEMM rate of a 2048×2048 matmul (the machine's reference point, which bench reports beside
// its step times).
double measure_gemm_gflops() {
  torch::NoGradGuard no_grad;
  const int64_t n = 2048;
  torch::Tensor a = torch::randn({n, n});
  torch::Tensor b = torch::randn({n, n});
  torch::Tensor c = torch::matmul(a, b);
  const double t = time_steps(5, "gemm 2048x2048", [&] { c = torch::matmul(a, b); });
  return 2.0 * n * n * n / t / 1e9;
}

template <typename T>
T get_or(const Json& config, const char* key, T fallback) {
  auto it = config.find(key);
  return it == config.end() || it->is_null() ? fallback : it->get<T>();
}

}  // namespace

double process_peak_rss_mb() {
  struct rusage usage {};
  getrusage(RUSAGE_SELF, &usage);
  return static_cast<double>(usage.ru_maxrss) / 1024.0;  // ru_maxrss is in KiB on Linux
}

BenchResult describe_bench_run(const BenchOptions& options) {
  BenchResult r;
  r.arch = options.config.empty() ? options.arch : options.config;
  r.batch = options.batch;
  r.seq = options.seq;
  r.threads = model::num_threads();
  r.bf16 = options.bf16;
  r.quantize = model::quantize_name(options.quantize);
  if (const char* core = std::getenv("OPENBLAS_CORETYPE")) r.openblas_coretype = core;
  if (const char* wait = std::getenv("OMP_WAIT_POLICY")) r.omp_wait_policy = wait;
  if (const char* t = std::getenv("OPENBLAS_THREAD_TIMEOUT")) r.openblas_thread_timeout = t;
  return r;
}

std::vector<std::string> bench_presets() {
  return {"deberta-v3-base", "deberta-v3-xsmall", "bert-base", "roberta-large", "tiny"};
}

Json bench_preset_config(const std::string& name) {
  if (name == "deberta-v3-base") return deberta_v3(768, 12, 12, 3072, 128100);
  if (name == "deberta-v3-xsmall") return deberta_v3(384, 12, 6, 1536, 128100);
  if (name == "tiny") return deberta_v3(32, 2, 4, 64, 1000);
  if (name == "bert-base") {
    return {{"model_type", "bert"},
            {"hidden_size", 768},
            {"num_hidden_layers", 12},
            {"num_attention_heads", 12},
            {"intermediate_size", 3072},
            {"hidden_act", "gelu"},
            {"hidden_dropout_prob", 0.1},
            {"attention_probs_dropout_prob", 0.1},
            {"max_position_embeddings", 512},
            {"type_vocab_size", 2},
            {"initializer_range", 0.02},
            {"layer_norm_eps", 1e-12},
            {"pad_token_id", 0},
            {"vocab_size", 30522},
            {"id2label", kNliLabels}};
  }
  if (name == "roberta-large") {
    return {{"model_type", "roberta"},
            {"hidden_size", 1024},
            {"num_hidden_layers", 24},
            {"num_attention_heads", 16},
            {"intermediate_size", 4096},
            {"hidden_act", "gelu"},
            {"hidden_dropout_prob", 0.1},
            {"attention_probs_dropout_prob", 0.1},
            {"max_position_embeddings", 514},
            {"type_vocab_size", 1},
            {"initializer_range", 0.02},
            {"layer_norm_eps", 1e-5},
            {"pad_token_id", 1},
            {"bos_token_id", 0},
            {"eos_token_id", 2},
            {"vocab_size", 50265},
            {"id2label", kNliLabels}};
  }
  std::string names;
  for (const auto& p : bench_presets()) names += (names.empty() ? "" : ", ") + p;
  throw UserError("--arch: unknown architecture \"" + name + "\" (one of " + names + ")");
}

Json bench_model_config(const BenchOptions& options, std::string* source) {
  Json config =
      options.config.empty() ? bench_preset_config(options.arch) : read_json_file(options.config);
  // An architecture config without a head size gets the 3-way coherence head (Hugging Face
  // would default to 2 labels).
  if (config.is_object() && !config.contains("id2label") && !config.contains("num_labels")) {
    config["id2label"] = kNliLabels;
  }
  *source = options.config.empty() ? "preset " + options.arch : options.config;
  return config;
}

double count_forward_flops(const Json& config, int batch, int seq) {
  const double t = static_cast<double>(batch) * seq;  // tokens
  const double h = get_or<double>(config, "hidden_size", 768);
  const double inter = get_or<double>(config, "intermediate_size", 4 * h);
  const double layers = get_or<double>(config, "num_hidden_layers", 12);
  double per_layer = 4 * 2 * t * h * h        // Q, K, V, output projections
                     + 2 * 2 * t * h * inter  // feed-forward in and out
                     + 2 * 2 * t * seq * h;   // scores and context
  if (get_or<std::string>(config, "model_type", "") == "deberta-v2" &&
      get_or<bool>(config, "relative_attention", false)) {
    // The reference projects all 2k relative positions in every layer and multiplies every
    // query with all of them (c2p) and every key with all of them (p2c).
    const int64_t buckets = get_or<int64_t>(config, "position_buckets", -1);
    int64_t span = buckets > 0 ? buckets : get_or<int64_t>(config, "max_relative_positions", -1);
    if (span < 1) span = get_or<int64_t>(config, "max_position_embeddings", 512);
    const double positions = 2.0 * static_cast<double>(span);
    Json types = config.value("pos_att_type", Json("p2c|c2p"));
    std::string joined = types.is_array() ? "" : types.get<std::string>();
    if (types.is_array()) {
      for (const auto& x : types) joined += x.get<std::string>() + "|";
    }
    const int terms =
        (joined.find("c2p") != std::string::npos) + (joined.find("p2c") != std::string::npos);
    per_layer += terms * 2 * positions * h * h;  // pos_key / pos_query projections
    per_layer += terms * 2 * t * positions * h;  // c2p and p2c score products
  }
  return per_layer * layers;
}

namespace {

// What `--mode` times: a training step, an inference batch, or both.
enum class BenchMode { kTrain, kInfer, kBoth };
const EnumNames<BenchMode> kBenchModes = {
    {BenchMode::kTrain, "train"}, {BenchMode::kInfer, "infer"}, {BenchMode::kBoth, "both"}};

}  // namespace

void check_quantize_options(const BenchOptions& options, bool trains) {
  if (options.quantize == model::Quantize::kNone) return;
  if (options.bf16) {
    throw UserError("bench: --quantize int8 and --bf16 are exclusive (int8 layers take float32)");
  }
  if (trains) {
    throw UserError(
        "bench: --quantize int8 is for inference only (int8 layers have no gradient): use --mode "
        "infer, or --infer-data without --data");
  }
}

std::string precision_name(const BenchResult& r) {
  if (r.quantize != "none") return r.quantize + " dynamic (" + r.qengine + ")";
  return r.bf16 ? "bf16 autocast" : "fp32";
}

BenchResult run_bench(const BenchOptions& options) {
  if (options.batch < 1 || options.seq < 4 || options.steps < 1) {
    throw UserError("bench: --batch, --steps must be >= 1 and --seq >= 4");
  }
  const std::optional<BenchMode> mode = enum_value(kBenchModes, options.mode);
  if (!mode) {
    throw UserError("bench: --mode must be train, infer or both, got \"" + options.mode + "\"");
  }
  check_quantize_options(options, *mode != BenchMode::kInfer);
  std::string source;
  const Json config = bench_model_config(options, &source);
  const int64_t vocab = get_or<int64_t>(config, "vocab_size", 0);
  const int64_t max_pos = get_or<int64_t>(config, "max_position_embeddings", 512);
  if (vocab < 8) throw UserError(source + ": vocab_size must be at least 8");
  if (options.seq + 2 > max_pos) {
    throw UserError(
        fmt::format("--seq {} exceeds this model's {} positions", options.seq, max_pos));
  }

  BenchResult r = describe_bench_run(options);

  torch::manual_seed(0);
  model::SequenceClassifier net = model::create_classifier(config, source);
  model::Batch batch;
  // Ids above the special tokens (RoBERTa's pad is 1), every example full length.
  batch.input_ids = torch::randint(5, vocab, {options.batch, options.seq}, torch::kInt64);
  batch.attention_mask = torch::ones({options.batch, options.seq}, torch::kInt64);
  if (net->uses_token_type_ids()) {
    batch.token_type_ids = torch::zeros({options.batch, options.seq}, torch::kInt64);
  }
  const auto num_labels = static_cast<int64_t>(net->config().id2label.size());
  const torch::Tensor labels = torch::randint(0, num_labels, {options.batch}, torch::kInt64);
  r.forward_gflop = count_forward_flops(config, options.batch, options.seq) / 1e9;

  if (*mode != BenchMode::kInfer) {
    std::vector<NamedParameter> params = named_parameters_for_decay(*net);
    AdamWOptions ao;
    ao.weight_decay = 0.01;
    AdamW optimizer(params, ao);
    net->train();
    r.train_step_s = time_steps(options.steps, "train step", [&] {
      torch::Tensor logits;
      {
        model::Bf16Autocast autocast(options.bf16);
        logits = net->forward(batch).to(torch::kFloat32);
      }
      torch::Tensor loss = label_smoothed_cross_entropy(logits, labels, 0.05);
      loss.backward();
      clip_grad_norm(params, 1.0);
      optimizer.step(5e-5);
      optimizer.zero_grad();
    });
    r.gflops = 3.0 * r.forward_gflop / r.train_step_s;
  }
  if (*mode != BenchMode::kTrain) {
    torch::NoGradGuard no_grad;
    net->eval();
    r.qengine = model::quantize_model(*net, options.quantize).engine;
    r.infer_batch_s = time_steps(options.steps, "inference batch", [&] {
      model::Bf16Autocast autocast(options.bf16);
      net->forward(batch);
    });
    r.infer_gflops = r.forward_gflop / r.infer_batch_s;
  }
  const double tokens = static_cast<double>(options.batch) * options.seq;
  r.tokens_per_s = tokens / (r.train_step_s > 0 ? r.train_step_s : r.infer_batch_s);
  r.peak_rss_mb = process_peak_rss_mb();  // before the GEMM probe, which allocates little anyway
  r.gemm_gflops = measure_gemm_gflops();
  return r;
}

OrderedJson BenchResult::to_json() const {
  OrderedJson j;
  j["arch"] = arch;
  j["batch"] = batch;
  j["seq"] = seq;
  j["threads"] = threads;
  j["bf16"] = bf16;
  j["quantize"] = quantize;
  j["qengine"] = qengine;
  // A mode that was not run has no time (null), not a time of 0 s.
  const auto measured = [](double v) { return v > 0 ? OrderedJson(v) : OrderedJson(nullptr); };
  j["train_step_s"] = measured(train_step_s);
  j["infer_batch_s"] = measured(infer_batch_s);
  j["tokens_per_s"] = tokens_per_s;
  j["forward_gflop"] = forward_gflop;
  j["gflops"] = measured(gflops);
  j["infer_gflops"] = measured(infer_gflops);
  j["gemm_gflops"] = gemm_gflops;
  j["peak_rss_mb"] = peak_rss_mb;
  j["openblas_coretype"] = openblas_coretype;
  j["omp_wait_policy"] = omp_wait_policy;
  j["openblas_thread_timeout"] = openblas_thread_timeout;
  return j;
}

std::string format_bench(const BenchResult& r) {
  std::string out = fmt::format("{} batch {} x {} tokens, {} threads{}\n", r.arch, r.batch, r.seq,
                                r.threads, ", " + precision_name(r));
  if (r.train_step_s > 0) {
    out += fmt::format("  training step   {:8.3f} s  {:7.1f} GFLOP/s  ({:.1f} GFLOP)\n",
                       r.train_step_s, r.gflops, 3 * r.forward_gflop);
  }
  if (r.infer_batch_s > 0) {
    out += fmt::format("  inference batch {:8.3f} s  {:7.1f} GFLOP/s  ({:.1f} GFLOP)\n",
                       r.infer_batch_s, r.infer_gflops, r.forward_gflop);
  }
  out += fmt::format("  tokens/s {:.0f}; fp32 GEMM (2048^2) {:.1f} GFLOP/s; peak RSS {:.0f} MB\n",
                     r.tokens_per_s, r.gemm_gflops, r.peak_rss_mb);
  out += "  FLOPs: the reference computation's matmuls (2 per multiply-add; see README)\n";
  return out;
}

}  // namespace cohex::train
