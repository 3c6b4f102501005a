#include "train/bench_data.h"

#include <fmt/format.h>
#include <torch/torch.h>

#include <algorithm>
#include <chrono>
#include <filesystem>

#include "core/error.h"
#include "core/pair_record.h"
#include "model/auto.h"
#include "model/autocast.h"
#include "model/predict.h"
#include "train/data.h"
#include "train/optimizer.h"
#include "train/option_table.h"

namespace cohex::train {

namespace {

using Clock = std::chrono::steady_clock;

double since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

// Length statistics of a tokenised split: longest and mean pair length in tokens.
SplitLengths lengths(const std::string& file, const EncodedSplit& split) {
  SplitLengths out;
  out.file = file;
  out.rows = static_cast<long long>(split.size());
  long long total = 0;
  for (const auto& e : split.encodings) {
    const auto n = static_cast<long long>(e.input_ids.size());
    out.longest = std::max(out.longest, n);
    total += n;
  }
  out.mean_length = split.size() ? static_cast<double>(total) / split.size() : 0.0;
  return out;
}

// `inputs` [batch, seq] right-padded to `length` tokens (pad id, mask 0, token type 0).
model::Batch pad_to(model::Batch inputs, int64_t length, long long pad_id) {
  const int64_t extra = length - inputs.input_ids.size(1);
  if (extra <= 0) return inputs;
  inputs.input_ids =
      torch::constant_pad_nd(inputs.input_ids, {0, extra}, static_cast<int64_t>(pad_id));
  inputs.attention_mask = torch::constant_pad_nd(inputs.attention_mask, {0, extra}, 0);
  if (inputs.token_type_ids.defined()) {
    inputs.token_type_ids = torch::constant_pad_nd(inputs.token_type_ids, {0, extra}, 0);
  }
  return inputs;
}

// The padding policies of data_bench_paddings, in its order.
enum class PaddingPolicy { kGlobal, kBatch, kBucket };
const EnumNames<PaddingPolicy> kPaddingPolicies = {{PaddingPolicy::kGlobal, "global"},
                                                   {PaddingPolicy::kBatch, "batch"},
                                                   {PaddingPolicy::kBucket, "bucket"}};

// The batches (row indices) of one epoch under `padding` (see data_bench_paddings).
std::vector<std::vector<int64_t>> epoch_batches(const EncodedSplit& split,
                                                PaddingPolicy padding,
                                                int64_t batch_size,
                                                int64_t epoch) {
  std::vector<int64_t> order =
      epoch_order(static_cast<int64_t>(split.size()), /*shuffle=*/true, /*seed=*/0, epoch);
  if (padding == PaddingPolicy::kBucket) {
    order = group_by_length(std::move(order), split, batch_size);
  }
  std::vector<std::vector<int64_t>> batches;
  for (size_t start = 0; start < order.size(); start += static_cast<size_t>(batch_size)) {
    const size_t end = std::min(order.size(), start + static_cast<size_t>(batch_size));
    batches.emplace_back(order.begin() + static_cast<int64_t>(start),
                         order.begin() + static_cast<int64_t>(end));
  }
  return batches;
}

void check_file(const std::string& path, const char* flag) {
  if (!std::filesystem::is_regular_file(path)) {
    throw UserError(fmt::format("{} {}: no such file", flag, path));
  }
}

}  // namespace

std::vector<std::string> data_bench_paddings() { return enum_spellings(kPaddingPolicies); }

namespace {

void check_data_bench_options(const BenchOptions& bench, const DataBenchOptions& options) {
  if (options.train.empty() && options.infer.empty()) {
    throw UserError("bench: --data or --infer-data is needed for a data benchmark");
  }
  if (options.tokenizer.empty()) {
    throw UserError(
        "bench: --tokenizer DIR (a Hugging Face folder with the tokenizer files) is "
        "needed with --data/--infer-data");
  }
  if (bench.batch < 1 || options.epochs < 1 || options.infer_batch < 1) {
    throw UserError("bench: --batch, --epochs and --infer-batch must be >= 1");
  }
  for (const auto& p : options.paddings) {
    if (!enum_value(kPaddingPolicies, p)) {
      throw UserError("bench: --padding must be global, batch or bucket, got \"" + p + "\"");
    }
  }
  check_quantize_options(bench, /*trains=*/!options.train.empty());
  if (!options.train.empty()) check_file(options.train, "--data");
  if (!options.infer.empty()) check_file(options.infer, "--infer-data");
  if (!std::filesystem::is_directory(options.tokenizer)) {
    throw UserError("--tokenizer " + options.tokenizer + ": not a folder");
  }
}

// What every timed policy shares: the architecture, the tokenizer, the head's output order and
// the authors' global padding length.
class DataBench {
 public:
  DataBench(const BenchOptions& bench, const DataBenchOptions& options)
      : bench_(bench),
        options_(options),
        config_(bench_model_config(bench, &source_)),
        tokenizer_(model::load_tokenizer(options.tokenizer)),
        output_index_(
            output_index_by_coherence(model::parse_classifier_config(config_, source_), source_)) {
    // The authors padded every pair to the longest of the whole dataset: here every file given.
    global_length_ = options.global_length > 0
                         ? options.global_length
                         : std::max(longest_of(options.train), longest_of(options.infer));
  }

  long long global_length() const { return global_length_; }

  /// options.epochs of training with `padding`; `lengths` receives the training file's lengths.
  EpochTiming time_epochs(const std::string& padding, SplitLengths* lengths_out) const;
  /// The authors' inference: every pair tokenised and padded to the dataset's longest, then one
  /// forward pass per pair.
  InferTiming time_authors_inference(model::SequenceClassifier& net,
                                     SplitLengths* lengths_out) const;
  /// cohex predict: one at a time without padding (batch_size 1), or batched (length-sorted,
  /// padded per batch); tokenisation included.
  InferTiming time_predict(model::SequenceClassifier& net,
                           int batch_size,
                           const std::vector<PairRecord>& rows) const;

  /// The architecture with the same random weights for every policy.
  model::SequenceClassifier fresh_model() const {
    torch::manual_seed(0);  // the same random weights for every policy
    return model::create_classifier(config_, source_);
  }

 private:
  EncodedSplit encode(const std::string& path) const {
    return encode_split(path, *tokenizer_, output_index_, options_.max_length,
                        /*allow_empty=*/false);
  }

  long long longest_of(const std::string& path) const {
    return path.empty() ? 0 : lengths(path, encode(path)).longest;
  }

  const BenchOptions& bench_;
  const DataBenchOptions& options_;
  std::string source_;
  Json config_;
  std::unique_ptr<model::Tokenizer> tokenizer_;
  std::vector<int64_t> output_index_;
  long long global_length_ = 0;
};

EpochTiming DataBench::time_epochs(const std::string& padding, SplitLengths* lengths_out) const {
  model::SequenceClassifier net = fresh_model();
  const bool token_types = net->uses_token_type_ids();
  const long long pad_id = tokenizer_->pad_id();
  EpochTiming timing;
  timing.padding = padding;
  const PaddingPolicy policy = *enum_value(kPaddingPolicies, padding);  // checked by the caller
  const auto start = Clock::now();
  const EncodedSplit split = encode(options_.train);
  timing.tokenize_s = since(start);
  *lengths_out = lengths(options_.train, split);

  std::vector<NamedParameter> params = named_parameters_for_decay(*net);
  AdamWOptions ao;
  ao.weight_decay = 0.01;
  AdamW optimizer(params, ao);
  net->train();
  for (int epoch = 0; epoch < options_.epochs; ++epoch) {
    const auto batches = epoch_batches(split, policy, bench_.batch, epoch);
    for (size_t b = 0; b < batches.size(); ++b) {
      LabelledBatch batch = make_batch(split, batches[b], pad_id, token_types);
      if (policy == PaddingPolicy::kGlobal) {
        batch.inputs = pad_to(batch.inputs, global_length_, pad_id);
      }
      timing.padded_tokens += batch.inputs.input_ids.numel();
      torch::Tensor logits;
      {
        model::Bf16Autocast autocast(bench_.bf16);
        logits = net->forward(batch.inputs).to(torch::kFloat32);
      }
      torch::Tensor loss = label_smoothed_cross_entropy(logits, batch.targets, 0.05);
      loss.backward();
      clip_grad_norm(params, 1.0);
      optimizer.step(5e-5);
      optimizer.zero_grad();
      ++timing.steps;
      if ((b + 1) % 16 == 0 || b + 1 == batches.size()) {
        fmt::print(stderr, "bench: epoch {} ({} padding): step {}/{}, {:.1f} s\n", epoch + 1,
                   padding, b + 1, batches.size(), since(start));
      }
    }
  }
  timing.seconds = since(start);
  return timing;
}

InferTiming DataBench::time_authors_inference(model::SequenceClassifier& net,
                                              SplitLengths* lengths_out) const {
  const long long pad_id = tokenizer_->pad_id();
  const bool token_types = net->uses_token_type_ids();
  InferTiming timing;
  timing.policy = "one-at-a-time-global";
  const auto start = Clock::now();
  const EncodedSplit split = encode(options_.infer);
  *lengths_out = lengths(options_.infer, split);
  torch::NoGradGuard no_grad;
  for (size_t i = 0; i < split.size(); ++i) {
    LabelledBatch one = make_batch(split, {static_cast<int64_t>(i)}, pad_id, token_types);
    one.inputs = pad_to(one.inputs, global_length_, pad_id);
    timing.padded_tokens += one.inputs.input_ids.numel();
    model::Bf16Autocast autocast(bench_.bf16);
    net->forward(one.inputs);
    ++timing.forwards;
    if ((i + 1) % 64 == 0) {
      fmt::print(stderr, "bench: inference (one at a time, global padding): {}/{}, {:.1f} s\n",
                 i + 1, split.size(), since(start));
    }
  }
  timing.seconds = since(start);
  return timing;
}

InferTiming DataBench::time_predict(model::SequenceClassifier& net,
                                    int batch_size,
                                    const std::vector<PairRecord>& rows) const {
  std::vector<std::pair<std::string, std::string>> pairs;
  for (const auto& row : rows) pairs.emplace_back(row.premise, row.hypothesis);
  InferTiming timing;
  timing.policy = batch_size == 1 ? "one-at-a-time" : "batched";
  model::PredictOptions po;
  po.batch_size = batch_size;
  po.max_length = options_.max_length;
  const auto start = Clock::now();
  {
    model::Bf16Autocast autocast(bench_.bf16);
    model::predict(*net, *tokenizer_, pairs, po);
  }
  timing.seconds = since(start);
  timing.forwards = (static_cast<long long>(pairs.size()) + batch_size - 1) / batch_size;
  fmt::print(stderr, "bench: inference ({}): {:.1f} s\n", timing.policy, timing.seconds);
  return timing;
}

}  // namespace

DataBenchResult run_data_bench(const BenchOptions& bench, const DataBenchOptions& options) {
  check_data_bench_options(bench, options);
  const DataBench data_bench(bench, options);
  DataBenchResult r;
  r.global_length = data_bench.global_length();
  r.setup = describe_bench_run(bench);
  if (!options.train.empty()) {
    r.train.file = options.train;  // named even when no padding policy was asked for
    for (const std::string& padding : options.paddings) {
      r.epochs.push_back(data_bench.time_epochs(padding, &r.train));
    }
  }
  if (!options.infer.empty()) {
    // One model for every inference policy.
    model::SequenceClassifier net = data_bench.fresh_model();
    net->eval();
    r.setup.qengine = model::quantize_model(*net, bench.quantize).engine;
    r.infer.push_back(data_bench.time_authors_inference(net, &r.test));
    const std::vector<PairRecord> rows = read_pairs_tsv(options.infer);
    for (const int batch_size : {1, options.infer_batch}) {
      r.infer.push_back(data_bench.time_predict(net, batch_size, rows));
    }
  }
  r.setup.peak_rss_mb = process_peak_rss_mb();
  return r;
}

OrderedJson SplitLengths::to_json() const {
  OrderedJson j;
  j["file"] = file;
  j["rows"] = rows;
  j["longest"] = longest;
  j["mean_length"] = mean_length;
  return j;
}

OrderedJson DataBenchResult::to_json() const {
  OrderedJson j;
  j["arch"] = setup.arch;
  j["batch"] = setup.batch;
  j["threads"] = setup.threads;
  j["bf16"] = setup.bf16;
  j["quantize"] = setup.quantize;
  j["qengine"] = setup.qengine;
  j["global_length"] = global_length;
  if (!train.file.empty()) {
    OrderedJson t = train.to_json();
    t["epochs"] = OrderedJson::array();
    for (const auto& e : epochs) {
      t["epochs"].push_back({{"padding", e.padding},
                             {"seconds", e.seconds},
                             {"tokenize_s", e.tokenize_s},
                             {"steps", e.steps},
                             {"padded_tokens", e.padded_tokens}});
    }
    j["train"] = t;
  }
  if (!test.file.empty()) {
    OrderedJson t = test.to_json();
    t["policies"] = OrderedJson::array();
    for (const auto& e : infer) {
      OrderedJson p = {{"policy", e.policy}, {"seconds", e.seconds}, {"forwards", e.forwards}};
      if (e.padded_tokens > 0) p["padded_tokens"] = e.padded_tokens;
      t["policies"].push_back(p);
    }
    j["infer"] = t;
  }
  j["peak_rss_mb"] = setup.peak_rss_mb;
  j["openblas_coretype"] = setup.openblas_coretype;
  j["omp_wait_policy"] = setup.omp_wait_policy;
  j["openblas_thread_timeout"] = setup.openblas_thread_timeout;
  return j;
}

std::string format_data_bench(const DataBenchResult& r) {
  std::string out =
      fmt::format("{} batch {}, {} threads, {}; global padding to {} tokens\n", r.setup.arch,
                  r.setup.batch, r.setup.threads, precision_name(r.setup), r.global_length);
  if (!r.epochs.empty()) {
    out += fmt::format("training epochs on {} ({} pairs, longest {} tokens, mean {:.1f}):\n",
                       r.train.file, r.train.rows, r.train.longest, r.train.mean_length);
    const EpochTiming* global = nullptr;
    for (const auto& e : r.epochs) {
      if (e.padding == "global") global = &e;
    }
    for (const auto& e : r.epochs) {
      out += fmt::format("  {:7} padding {:9.1f} s  ({} steps, {} tokens with padding)", e.padding,
                         e.seconds, e.steps, e.padded_tokens);
      if (global && &e != global)
        out += fmt::format("  {:.2f}x faster", global->seconds / e.seconds);
      out += "\n";
    }
  }
  if (!r.infer.empty()) {
    out += fmt::format("inference over {} ({} pairs, longest {} tokens, mean {:.1f}):\n",
                       r.test.file, r.test.rows, r.test.longest, r.test.mean_length);
    const double authors = r.infer.front().seconds;
    for (const auto& e : r.infer) {
      out += fmt::format("  {:21} {:9.1f} s  ({} forward passes)", e.policy, e.seconds, e.forwards);
      if (&e != &r.infer.front()) out += fmt::format("  {:.2f}x faster", authors / e.seconds);
      out += "\n";
    }
  }
  out += fmt::format("  peak RSS {:.0f} MB\n", r.setup.peak_rss_mb);
  return out;
}

}  // namespace cohex::train
