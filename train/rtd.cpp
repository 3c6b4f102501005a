#include "train/rtd.h"

#include <fmt/format.h>
#include <torch/torch.h>

#include <cmath>

#include "core/error.h"
#include "core/file_util.h"
#include "core/progress.h"
#include "model/activation.h"
#include "model/autocast.h"
#include "model/deberta_v2.h"
#include "model/deberta_v2_mlm.h"
#include "model/weights.h"

namespace cohex::train {
namespace fs = std::filesystem;

namespace {

// The generator's samples come from streams of their own, apart from the masks'.
constexpr uint64_t kSampleStream = 0x73616d706c652d74ULL;     // "sample-t"
constexpr uint64_t kValSampleStream = 0x73616d706c652d76ULL;  // "sample-v"
constexpr const char* kDeltaFile = "rtd_state.safetensors";
constexpr const char* kWordEmbeddings = "embeddings.word_embeddings.weight";

}  // namespace

RtdHeadImpl::RtdHeadImpl(const model::DebertaV2Config& c)
    : act_(model::make_activation(c.hidden_act, "hidden_act")) {
  const int64_t h = c.hidden_size;
  dense_ = register_module("dense", torch::nn::Linear(h, h));
  layer_norm_ = register_module(
      "LayerNorm", torch::nn::LayerNorm(torch::nn::LayerNormOptions({h}).eps(c.layer_norm_eps)));
  classifier_ = register_module("classifier", torch::nn::Linear(h, 1));
}

torch::Tensor RtdHeadImpl::forward(const torch::Tensor& hidden) {
  const torch::Tensor context = hidden.narrow(/*dim=*/1, 0, 1);  // [batch, 1, hidden]
  return classifier_(act_(dense_(layer_norm_(context + hidden)))).squeeze(-1);
}

RtdModelImpl::RtdModelImpl(const Json& generator_config,
                           const Json& discriminator_config,
                           const std::string& source)
    : config_(model::parse_deberta_v2_config(discriminator_config, source)),
      raw_config_(discriminator_config) {
  model::log_ignored_config_keys(config_, source);
  generator_ = register_module(
      "generator", model::make_deberta_v2_mlm(generator_config, source + " (generator)"));
  deberta_ = register_module("deberta", model::DebertaV2Model(config_, model::DebertaV2Options{}));
  head_ = register_module("mask_predictions", RtdHead(config_));
  // Hugging Face's initialisation for the discriminator and its head (the generator has had
  // its own in make_deberta_v2_mlm).
  model::init_deberta_v2_weights(*deberta_, config_.base.initializer_range);
  model::init_deberta_v2_weights(*head_, config_.base.initializer_range);
  torch::NoGradGuard no_grad;
  deberta_->word_embeddings()->weight.zero_();  // E_Δ = 0: the discriminator starts with E_G
}

torch::Tensor RtdModelImpl::discriminate(const model::Batch& batch) {
  const torch::Tensor table =
      generator_->word_embeddings().detach() + deberta_->word_embeddings()->weight;
  const torch::Tensor embeds =
      torch::embedding(table, batch.input_ids, config_.pad_token_id.value_or(-1));
  return head_(deberta_->forward_embeds(embeds, batch));
}

model::TensorMap RtdModelImpl::discriminator_weights() const {
  model::TensorMap out;
  for (const auto& [k, v] : model::state_dict(*deberta_)) out["deberta." + k] = v;
  for (const auto& [k, v] : model::state_dict(*head_)) out["mask_predictions." + k] = v;
  torch::NoGradGuard no_grad;
  out["deberta." + std::string(kWordEmbeddings)] =
      generator_->word_embeddings().detach() + deberta_->word_embeddings()->weight.detach();
  return out;
}

torch::Tensor RtdModelImpl::delta() const { return deberta_->word_embeddings()->weight; }

void RtdModelImpl::load(const fs::path& dir) {
  const std::string source = dir.string();
  if (!fs::is_regular_file(dir / kDeltaFile) || !fs::is_directory(dir / "generator")) {
    throw UserError(source + ": not an RTD folder (generator/ and " + kDeltaFile +
                    " expected); start RTD from an architecture .json or an RTD run's folder");
  }
  model::LoadReport g = model::load_masked_lm_weights(
      *generator_, model::read_model_weights(dir / "generator"), source + "/generator");
  model::TensorMap weights = model::read_model_weights(dir);
  weights["deberta." + std::string(kWordEmbeddings)] =
      model::read_safetensors(dir / kDeltaFile).at("delta");
  model::TensorMap encoder, head;
  for (const auto& [k, v] : weights) {
    if (k.rfind("deberta.", 0) == 0) encoder[k.substr(8)] = v;
    if (k.rfind("mask_predictions.", 0) == 0) head[k.substr(17)] = v;
  }
  const double std = config_.base.initializer_range;
  model::LoadReport e = model::load_weights(*deberta_, encoder, source, std);
  model::LoadReport h = model::load_weights(*head_, head, source, std);
  for (const model::LoadReport* r : {&g, &e, &h}) {
    if (!r->missing.empty()) {
      throw UserError(source + ": the RTD folder lacks " + r->missing.front());
    }
  }
}

void RtdModelImpl::save(const model::Tokenizer& tokenizer, const fs::path& dir) {
  OrderedJson config = OrderedJson::parse(raw_config_.dump());
  config["architectures"] = OrderedJson::array({"DebertaV2Model"});
  config["model_type"] = "deberta-v2";
  config.erase("id2label");
  config.erase("label2id");
  const model::TensorMap tensors = discriminator_weights();
  write_dir_atomic(dir, [&](const fs::path& tmp) {
    write_file_atomic(tmp / "config.json", config.dump(2) + "\n");
    model::write_safetensors(tmp / "model.safetensors", tensors, {{"format", "pt"}});
    tokenizer.save(tmp);
    model::save_masked_lm(*generator_, tokenizer, tmp / "generator");
    model::write_safetensors(tmp / kDeltaFile, {{"delta", delta().detach()}},
                             {{"format", "cohex-rtd-delta-v1"}});
  });
}

namespace {

/// What one batch gives.
struct RtdScore {
  torch::Tensor mlm;   // generator MLM loss (mean or sum)
  torch::Tensor rtd;   // discriminator BCE (mean or sum over real tokens)
  int64_t masked = 0;  // chosen tokens
  int64_t mlm_correct = 0;
  int64_t tokens = 0;    // real tokens
  int64_t replaced = 0;  // of them, replaced
  int64_t rtd_correct = 0;
};

class RtdObjective : public PretrainObjective {
 public:
  RtdObjective(const PretrainConfig& config, const std::optional<fs::path>& checkpoint)
      : PretrainObjective(config.train.group_by_length),
        bf16_(config.train.bf16),
        seed_(static_cast<uint64_t>(config.train.seed)),
        weight_(config.objective.rtd_weight) {
    PretrainInit init = resolve_pretrain_init(config, checkpoint);
    const std::string source = init.config_file.string();
    const Json generator =
        rtd_generator_config(init.architecture, config.objective.generator, source);
    model_ = RtdModel(generator, init.architecture, source);
    if (!init.folder.empty()) model_->load(init.folder);
    const auto& g = model_->generator().config();
    load_data(config, init, checkpoint.has_value(), model_->config(),
              fmt::format("a fresh {}-layer DeBERTa-v2 discriminator of width {} with a {}-layer "
                          "generator of width {} ({} parameters in all)",
                          model_->config().num_hidden_layers, model_->config().hidden_size,
                          g.num_hidden_layers, g.hidden_size, parameter_count(*model_)));
  }

  torch::nn::Module& module() override { return *model_; }

  StepLoss loss(const std::vector<int64_t>& rows, int64_t step) override {
    MaskedBatch b = data_->training_batch(rows, step);
    at::Generator gen = masking_generator(seed_ ^ kSampleStream ^ data_->rank_stream(),
                                          static_cast<uint64_t>(step));
    RtdScore s = score(b, gen, /*sum=*/false);
    StepLoss out;
    out.loss = s.mlm + weight_ * s.rtd;
    out.examples = static_cast<int64_t>(rows.size());
    out.tokens = s.tokens;
    out.extra["mlm_loss"] = s.mlm.item<double>();
    out.extra["rtd_loss"] = s.rtd.item<double>();
    return out;
  }

  Validation validate() override {
    torch::NoGradGuard no_grad;
    const bool was_training = model_->is_training();
    model_->eval();
    // Per batch: the MLM and RTD loss sums, masked tokens, right MLM predictions, tokens,
    // replaced tokens, right RTD predictions.
    const std::vector<double> t = validation_totals(7, [&](size_t i) {
      // The sampling stream is the batch's, not the rank's: every rank scores the same task.
      at::Generator gen = masking_generator(seed_ ^ kValSampleStream, i);
      RtdScore s = score(data_->validation()[i], gen, /*sum=*/true);
      return std::vector<double>{s.mlm.item<double>(),
                                 s.rtd.item<double>(),
                                 static_cast<double>(s.masked),
                                 static_cast<double>(s.mlm_correct),
                                 static_cast<double>(s.tokens),
                                 static_cast<double>(s.replaced),
                                 static_cast<double>(s.rtd_correct)};
    });
    const double mlm = t[0], rtd = t[1];
    const auto masked = static_cast<int64_t>(t[2]), mlm_correct = static_cast<int64_t>(t[3]),
               tokens = static_cast<int64_t>(t[4]), replaced = static_cast<int64_t>(t[5]),
               rtd_correct = static_cast<int64_t>(t[6]);
    if (was_training) model_->train();
    auto ratio = [](double a, int64_t b) { return b > 0 ? a / static_cast<double>(b) : 0.0; };
    Validation v;
    const double mlm_loss = ratio(mlm, masked), rtd_loss = ratio(rtd, tokens);
    v.loss = mlm_loss + weight_ * rtd_loss;
    v.macro_f1 = ratio(static_cast<double>(rtd_correct), tokens);
    v.metrics["loss"] = v.loss;
    v.metrics["mlm_loss"] = mlm_loss;
    v.metrics["mlm_accuracy"] = ratio(static_cast<double>(mlm_correct), masked);
    v.metrics["rtd_loss"] = rtd_loss;
    v.metrics["rtd_accuracy"] = v.macro_f1;
    v.metrics["replaced_share"] = ratio(static_cast<double>(replaced), tokens);
    v.metrics["masked_tokens"] = masked;
    v.summary = fmt::format("val loss {:.4f} (MLM {:.4f}, RTD {:.4f}, RTD accuracy {:.4f})", v.loss,
                            mlm_loss, rtd_loss, v.macro_f1);
    return v;
  }

  void save(const fs::path& dir) override { model_->save(data_->tokenizer(), dir); }

 private:
  RtdScore score(const MaskedBatch& b, at::Generator& gen, bool sum) {
    RtdScore s;
    const torch::Tensor chosen = b.masked.labels.ne(-100);  // [batch, seq]
    const torch::Tensor targets = b.masked.labels.index({chosen});
    model::Batch in = b.inputs;
    in.input_ids = b.masked.input_ids;
    torch::Tensor hidden;
    {
      model::Bf16Autocast autocast(bf16_);
      hidden = model_->generator().encode(in).index({chosen});
    }
    MlmScore m = mlm_score(model_->generator(), hidden, targets, bf16_, sum);
    s.mlm = m.loss;
    s.masked = m.count;
    s.mlm_correct = m.correct;
    // The generator's samples replace the chosen tokens (make_electra_data: multinomial over
    // softmax(logits), temperature 1); no gradient flows through the sampling.
    torch::Tensor replaced = b.inputs.input_ids.clone();
    {
      torch::NoGradGuard no_grad;
      const torch::Tensor probs = torch::softmax(m.logits.detach(), /*dim=*/1);
      replaced.index_put_({chosen}, torch::multinomial(probs, 1, false, gen).squeeze(1));
    }
    const torch::Tensor labels = replaced_token_labels(b.inputs.input_ids, replaced);
    const torch::Tensor real = b.inputs.attention_mask.ne(0);
    model::Batch disc = b.inputs;
    disc.input_ids = replaced;
    torch::Tensor logits;
    {
      model::Bf16Autocast autocast(bf16_);
      logits = model_->discriminate(disc).to(torch::kFloat32).index({real});  // [tokens]
    }
    const torch::Tensor y = labels.index({real});
    namespace F = torch::nn::functional;
    s.rtd =
        sum ? F::binary_cross_entropy_with_logits(
                  logits, y, F::BinaryCrossEntropyWithLogitsFuncOptions().reduction(torch::kSum))
            : F::binary_cross_entropy_with_logits(logits, y);
    s.tokens = y.numel();
    s.replaced = y.sum().item<int64_t>();
    if (sum) s.rtd_correct = logits.gt(0).eq(y.gt(0.5)).sum().item<int64_t>();
    return s;
  }

  bool bf16_;
  uint64_t seed_;
  double weight_;
  RtdModel model_{nullptr};
};

}  // namespace

Json rtd_generator_config(const Json& discriminator,
                          const Json& overrides,
                          const std::string& source) {
  Json g = discriminator;
  if (!overrides.contains("num_hidden_layers")) {
    g["num_hidden_layers"] =
        std::max<int64_t>(1, discriminator.value("num_hidden_layers", int64_t{12}) / 2);
  }
  for (auto it = overrides.begin(); it != overrides.end(); ++it) g[it.key()] = it.value();
  const model::DebertaV2Config d = model::parse_deberta_v2_config(discriminator, source);
  const model::DebertaV2Config c = model::parse_deberta_v2_config(g, source + " (generator)");
  const int64_t dw = d.embedding_size > 0 ? d.embedding_size : d.hidden_size;
  const int64_t gw = c.embedding_size > 0 ? c.embedding_size : c.hidden_size;
  if (dw != gw || c.vocab_size != d.vocab_size) {
    throw UserError(fmt::format(
        "{}: objective.generator: the generator's word embeddings ({} × {}) must have the "
        "discriminator's shape ({} × {}) to be shared; set embedding_size",
        source, c.vocab_size, gw, d.vocab_size, dw));
  }
  return g;
}

torch::Tensor replaced_token_labels(const torch::Tensor& original_ids,
                                    const torch::Tensor& replaced_ids) {
  return replaced_ids.ne(original_ids).to(torch::kFloat32);
}

std::unique_ptr<PretrainObjective> make_rtd_objective(const PretrainConfig& config,
                                                      const std::optional<fs::path>& checkpoint) {
  return std::make_unique<RtdObjective>(config, checkpoint);
}

}  // namespace cohex::train
