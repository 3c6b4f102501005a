#include "train/pretrain_data.h"

#include <fmt/format.h>
#include <torch/torch.h>

#include <cmath>

#include "core/error.h"
#include "core/file_util.h"
#include "core/progress.h"
#include "model/autocast.h"
#include "train/data.h"
#include "train/distributed.h"

namespace cohex::train {
namespace fs = std::filesystem;

namespace {

// Validation masks are drawn from their own stream, apart from every training step's.
constexpr uint64_t kValidationStream = 0x76616c6964617465ULL;  // "validate"
// Ranks past 0 of a data-parallel run: "rank" then the rank in the low 24 bits.
constexpr uint64_t kRankStream = 0x72616e6b00000000ULL;

}  // namespace

PretrainData::PretrainData(const PretrainConfig& config,
                           const fs::path& tokenizer_dir,
                           bool with_token_types)
    : masking_(config.objective.masking),
      seed_(static_cast<uint64_t>(config.train.seed)),
      token_types_(with_token_types) {
  tokenizer_ = std::make_unique<model::DebertaV2Tokenizer>(tokenizer_dir);
  const auto& specials = tokenizer_->special_tokens();
  if (!specials.mask) {
    throw UserError(tokenizer_dir.string() + ": the tokenizer has no [MASK] token");
  }
  mask_id_ = tokenizer_->token_to_id(specials.mask->content);
  pad_id_ = tokenizer_->pad_id();
  random_ids_ = tokenizer_->size();

  const CorpusOptions& c = config.corpus;
  std::vector<CorpusText> texts = read_corpus(c.files, c.exclude_task_types);
  std::vector<CorpusText> val_texts;
  if (!c.val_files.empty()) {
    val_texts = read_corpus(c.val_files, c.exclude_task_types);
  } else {
    // Every k-th example is held out, evenly over the corpus, up to max_val_examples.
    const auto k = static_cast<size_t>(std::max(2.0, std::round(1.0 / c.val_fraction)));
    std::vector<CorpusText> kept;
    for (size_t i = 0; i < texts.size(); ++i) {
      const bool held =
          i % k == k - 1 && val_texts.size() < static_cast<size_t>(c.max_val_examples);
      (held ? val_texts : kept).push_back(std::move(texts[i]));
    }
    texts = std::move(kept);
  }
  if (val_texts.size() > static_cast<size_t>(c.max_val_examples)) {
    val_texts.resize(static_cast<size_t>(c.max_val_examples));
  }
  if (texts.empty()) throw UserError("corpus.files hold no training example");
  if (val_texts.empty()) throw UserError("the corpus leaves no validation example");
  const int max_len = config.model.max_length;
  train_ = tokenize_corpus(texts, *tokenizer_, max_len);
  lengths_ = train_.lengths();
  TokenizedCorpus val = tokenize_corpus(val_texts, *tokenizer_, max_len);
  status("cohex pretrain: {} training examples ({} tokens), {} validation examples\n",
         train_.size(), train_.tokens(), val.size());
  const int64_t bs = config.train.batch_size;
  for (int64_t first = 0; first < val.size(); first += bs) {
    std::vector<int64_t> rows;
    for (int64_t r = first; r < std::min(val.size(), first + bs); ++r) rows.push_back(r);
    at::Generator gen = masking_generator(seed_ ^ kValidationStream, first / bs);
    validation_.push_back(masked(val, rows, gen));
  }
}

MaskedBatch PretrainData::training_batch(const std::vector<int64_t>& rows, int64_t step) const {
  at::Generator gen = masking_generator(seed_ ^ rank_stream_, static_cast<uint64_t>(step));
  return masked(train_, rows, gen);
}

void PretrainData::set_rank(int rank) {
  rank_stream_ = rank == 0 ? 0 : kRankStream | static_cast<uint64_t>(rank);
}

MaskedBatch PretrainData::masked(const TokenizedCorpus& corpus,
                                 const std::vector<int64_t>& rows,
                                 at::Generator& generator) const {
  TokenizedCorpus::Batch b = corpus.batch(rows, pad_id_, token_types_);
  MaskedTokens m = mask_tokens(b.inputs.input_ids, b.maskable, b.word_index, masking_, mask_id_,
                               random_ids_, generator);
  return MaskedBatch{b.inputs, m};
}

PretrainInit resolve_pretrain_init(const PretrainConfig& config,
                                   const std::optional<fs::path>& checkpoint) {
  PretrainInit init;
  const fs::path from = checkpoint ? *checkpoint : fs::path(config.model.init);
  const bool folder = fs::is_directory(from);
  init.config_file = folder ? from / "config.json" : from;
  init.architecture = read_json_file(init.config_file.string());
  if (!init.architecture.is_object()) {
    throw UserError(init.config_file.string() + ": expected a JSON object");
  }
  if (config.model.dropout) {
    init.architecture["hidden_dropout_prob"] = *config.model.dropout;
    init.architecture["attention_probs_dropout_prob"] = *config.model.dropout;
  }
  if (folder) init.folder = from;
  init.tokenizer_dir = folder ? from : from.parent_path();
  if (!checkpoint && !config.model.tokenizer.empty()) init.tokenizer_dir = config.model.tokenizer;
  return init;
}

void PretrainObjective::load_data(const PretrainConfig& config,
                                  const PretrainInit& init,
                                  bool resuming,
                                  const model::DebertaV2Config& model_config,
                                  const std::string& fresh) {
  if (init.folder.empty()) {
    status("cohex pretrain: {}\n", fresh);
  } else {
    status("cohex pretrain: {} {}\n", resuming ? "resuming from" : "continuing from",
           init.folder.string());
  }
  data_ =
      std::make_unique<PretrainData>(config, init.tokenizer_dir, model_config.type_vocab_size > 0);
  check_vocab_size(model_config.vocab_size, data_->vocab_size(), init.config_file);
}

std::vector<int64_t> PretrainObjective::arrange(std::vector<int64_t> order,
                                                int64_t batch_size) const {
  return group_by_length_ ? group_by_length(std::move(order), data().lengths(), batch_size) : order;
}

void PretrainObjective::distribute(ProcessGroup* group) {
  group_ = group;
  data_->set_rank(group ? group->rank() : 0);
}

std::vector<double> PretrainObjective::validation_totals(
    size_t fields, const std::function<std::vector<double>(size_t i)>& score) const {
  const size_t batches = data_->validation().size();
  const size_t world = group_ ? static_cast<size_t>(group_->world_size()) : 1;
  const size_t rank = group_ ? static_cast<size_t>(group_->rank()) : 0;
  std::vector<double> per_batch(batches * fields, 0.0);  // [batch, field]
  for (size_t i = rank; i < batches; i += world) {
    const std::vector<double> row = score(i);
    std::copy(row.begin(), row.end(), per_batch.begin() + static_cast<long>(i * fields));
  }
  if (world > 1) {
    torch::Tensor t = torch::from_blob(per_batch.data(), {static_cast<int64_t>(per_batch.size())},
                                       torch::kFloat64);
    group_->sum_in_place(t);  // in place, in per_batch's memory
  }
  std::vector<double> totals(fields, 0.0);
  for (size_t i = 0; i < batches; ++i) {
    for (size_t f = 0; f < fields; ++f) totals[f] += per_batch[i * fields + f];
  }
  return totals;
}

int64_t parameter_count(torch::nn::Module& module) {
  int64_t n = 0;
  for (const auto& p : module.parameters()) n += p.numel();
  return n;
}

void check_vocab_size(int64_t model_vocab, int64_t tokenizer_ids, const fs::path& source) {
  if (model_vocab < tokenizer_ids) {
    throw UserError(fmt::format(
        "{}: vocab_size {} is smaller than the tokenizer's {} ids; set vocab_size to {} (as "
        "`cohex vocab --architecture` does)",
        source.string(), model_vocab, tokenizer_ids, tokenizer_ids));
  }
}

MlmScore mlm_score(model::DebertaV2ForMaskedLMImpl& model,
                   const torch::Tensor& hidden,
                   const torch::Tensor& targets,
                   bool bf16,
                   bool sum) {
  MlmScore s;
  {
    model::Bf16Autocast autocast(bf16);
    // Only the chosen rows go through the head: the vocabulary projection is the largest
    // matmul of a small model, and no other row has a target.
    s.logits = model.predict(hidden).to(torch::kFloat32);  // [chosen, vocab]
  }
  namespace F = torch::nn::functional;
  s.loss =
      sum ? F::cross_entropy(s.logits, targets, F::CrossEntropyFuncOptions().reduction(torch::kSum))
          : F::cross_entropy(s.logits, targets);
  s.count = targets.numel();
  if (sum) s.correct = s.logits.argmax(/*dim=*/1).eq(targets).sum().item<int64_t>();
  return s;
}

}  // namespace cohex::train
