#pragma once
// DeBERTa-v3's replaced token detection (He et al. 2021, "DeBERTaV3: Improving DeBERTa using
// ELECTRA-Style Pre-Training with Gradient-Disentangled Embedding Sharing"; microsoft/DeBERTa
// apps/tasks/rtd_task.py and apps/models/replaced_token_detection_model.py) as an objective of
// the one training loop:
//   - a generator (a DebertaV2ForMaskedLM, by default half the discriminator's layers) learns
//     MLM on the masked batch;
//   - its predictions at the masked positions are sampled (softmax, temperature 1) into the
//     input, and the discriminator (a DebertaV2Model + the RTD head) learns to tell, for every
//     real token, whether it was replaced (binary cross entropy);
//   - gradient-disentangled embedding sharing (GDES): the discriminator's word embeddings are
//     E_G.detach() + E_Δ, E_Δ starting at zero, so that the RTD loss moves only E_Δ and the MLM
//     loss only E_G;
//   - loss = MLM + rtd_weight · RTD.
// A saved folder is the discriminator as a Hugging Face DeBERTa-v2 folder (config.json with
// architectures ["DebertaV2Model"], deberta.* weights with the merged E_G + E_Δ, the RTD head
// under mask_predictions.* — the DeBERTa repository's name — and the tokenizer), which `cohex
// train` takes as model.init; plus generator/ (a DebertaV2ForMaskedLM folder) and
// rtd_state.safetensors (E_Δ itself, which --resume needs bit for bit).

#include <torch/torch.h>

#include <filesystem>
#include <memory>
#include <optional>

#include "model/activation.h"
#include "model/deberta_v2.h"
#include "model/deberta_v2_mlm.h"
#include "train/pretrain_data.h"
#include "train/pretrain_options.h"

namespace cohex::train {

/// The RTD head (ReplacedTokenDetectionModel's mask_predictions): the first token's state is
/// added to every token's, then LayerNorm → dense → hidden_act → classifier, one logit per
/// token: [batch, seq, hidden] → [batch, seq].
class RtdHeadImpl : public torch::nn::Module {
 public:
  explicit RtdHeadImpl(const model::DebertaV2Config& config);
  torch::Tensor forward(const torch::Tensor& hidden);

 private:
  model::Activation act_;
  torch::nn::Linear dense_{nullptr};
  torch::nn::LayerNorm layer_norm_{nullptr};
  torch::nn::Linear classifier_{nullptr};
};
TORCH_MODULE(RtdHead);

/// Generator, discriminator encoder and head as one module (for the optimiser): children
/// "generator" (DebertaV2ForMaskedLM), "deberta" (the discriminator's DebertaV2Model, whose own
/// word-embedding table holds E_Δ) and "mask_predictions" (RtdHead).
class RtdModelImpl : public torch::nn::Module {
 public:
  /// Fresh weights (Hugging Face's initialisation; E_Δ zero).
  RtdModelImpl(const Json& generator_config,
               const Json& discriminator_config,
               const std::string& source);

  model::DebertaV2ForMaskedLMImpl& generator() { return *generator_; }
  const model::DebertaV2Config& config() const { return config_; }

  /// Discriminator logits [batch, seq] of `batch` (input_ids already replaced), through the
  /// shared table E_G.detach() + E_Δ.
  torch::Tensor discriminate(const model::Batch& batch);

  /// The discriminator's weights under their folder keys, E_G + E_Δ merged.
  model::TensorMap discriminator_weights() const;

  /// E_Δ, [vocab_size, embedding_size] (the parameter itself).
  torch::Tensor delta() const;

  // Module's archive overloads stay callable beside the folder ones below.
  using torch::nn::Module::load;
  using torch::nn::Module::save;

  /// Writes the RTD folder (see the top of this file) atomically.
  void save(const model::Tokenizer& tokenizer, const std::filesystem::path& dir);

  /// Loads a folder written by save. UserError naming the folder when it is not one.
  void load(const std::filesystem::path& dir);

 private:
  model::DebertaV2Config config_;
  Json raw_config_;
  model::DebertaV2ForMaskedLM generator_{nullptr};
  model::DebertaV2Model deberta_{nullptr};
  RtdHead head_{nullptr};
};
TORCH_MODULE(RtdModel);

/// The generator's config.json: the discriminator's with `overrides` applied; without a
/// num_hidden_layers override, half the discriminator's layers (at least one). UserError naming
/// `source` when the generator's word embeddings could not be shared (another embedding width).
Json rtd_generator_config(const Json& discriminator,
                          const Json& overrides,
                          const std::string& source);

/// Replaced-token labels [batch, seq] float32: 1 where `replaced_ids` differs from
/// `original_ids`, else 0 — a sampled token equal to the original is not a replacement
/// (ReplacedTokenDetectionModel's (labels > 0) & (labels != input_ids)). The loss reads them on
/// real tokens only (attention_mask 1).
torch::Tensor replaced_token_labels(const torch::Tensor& original_ids,
                                    const torch::Tensor& replaced_ids);

/// The RTD objective for `config` (from the checkpoint when resuming).
std::unique_ptr<PretrainObjective> make_rtd_objective(
    const PretrainConfig& config, const std::optional<std::filesystem::path>& checkpoint);

}  // namespace cohex::train
