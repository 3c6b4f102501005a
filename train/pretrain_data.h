#pragma once
// What every pre-training objective reads: the tokenizer, the training corpus, and
// the validation examples with masks drawn once, so that every validation scores the same task.

#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <vector>

#include "core/json_fields.h"
#include "model/deberta_v2_mlm.h"
#include "model/tokenizer_deberta_v2.h"
#include "train/corpus.h"
#include "train/loop.h"
#include "train/masking.h"
#include "train/pretrain_options.h"

namespace cohex::train {

/// One masked batch: the inputs (with their unmasked ids) and the masking.
struct MaskedBatch {
  model::Batch inputs;  // padded; input_ids are the original ids
  MaskedTokens masked;  // the masked ids and the labels
};

/// The tokenizer, the corpus split into training and validation examples, and the masking.
class PretrainData {
 public:
  /// Loads the tokenizer from `tokenizer_dir`, reads and splits config.corpus (val_files, or
  /// every round(1 / val_fraction)-th example held out, at most max_val_examples), tokenises
  /// both to config.model.max_length and draws the validation masks from train.seed.
  /// `with_token_types`: whether batches carry token_type_ids (the model's type_vocab_size > 0).
  PretrainData(const PretrainConfig& config,
               const std::filesystem::path& tokenizer_dir,
               bool with_token_types);

  const model::DebertaV2Tokenizer& tokenizer() const { return *tokenizer_; }
  const TokenizedCorpus& train() const { return train_; }
  const std::vector<int64_t>& lengths() const { return lengths_; }
  const std::vector<MaskedBatch>& validation() const { return validation_; }

  /// The training rows `rows` masked for optimiser step `step` (masking_generator(seed ^
  /// rank_stream(), step)).
  MaskedBatch training_batch(const std::vector<int64_t>& rows, int64_t step) const;

  /// Data-parallel runs: every rank masks its shard of a step from a stream of its
  /// own, or two ranks' rows would share one random draw (one mask pattern per row slot); rank
  /// 0 keeps one process's stream, so a one-process run is unchanged. The validation masks stay
  /// common to all ranks (every rank scores the same task).
  void set_rank(int rank);

  /// What this rank XORs into the seed of its training streams: 0 on rank 0.
  uint64_t rank_stream() const { return rank_stream_; }

  /// The number of ids a model must embed (the tokenizer's size, [MASK] included).
  int64_t vocab_size() const { return random_ids_; }

 private:
  MaskedBatch masked(const TokenizedCorpus& corpus,
                     const std::vector<int64_t>& rows,
                     at::Generator& generator) const;

  MaskingOptions masking_;
  uint64_t seed_ = 0;
  uint64_t rank_stream_ = 0;
  bool token_types_ = false;
  std::unique_ptr<model::DebertaV2Tokenizer> tokenizer_;
  int64_t mask_id_ = 0;
  int64_t pad_id_ = 0;
  int64_t random_ids_ = 0;
  TokenizedCorpus train_;
  std::vector<int64_t> lengths_;
  std::vector<MaskedBatch> validation_;
};

}  // namespace cohex::train

namespace cohex::train {

/// Where a pre-training run's model comes from.
struct PretrainInit {
  Json architecture;                  // config.json of the model (dropout override applied)
  std::filesystem::path config_file;  // the file it came from, for messages
  std::filesystem::path folder;       // the model folder to load weights from; empty = fresh
  std::filesystem::path tokenizer_dir;
};

/// The init of `config` (an architecture .json: fresh weights, tokenizer from model.tokenizer
/// or the file's folder; or a model folder: its weights and tokenizer), or the checkpoint's
/// folder when resuming.
PretrainInit resolve_pretrain_init(const PretrainConfig& config,
                                   const std::optional<std::filesystem::path>& checkpoint);

/// A pre-training objective (MLM, RTD): an Objective over PretrainData.
class PretrainObjective : public Objective {
 public:
  const PretrainData& data() const { return *data_; }
  int64_t examples() const override { return data_->train().size(); }
  std::vector<int64_t> arrange(std::vector<int64_t> order, int64_t batch_size) const override;

  /// Data-parallel runs (`group` outlives the objective): the rank's own training
  /// streams (PretrainData::set_rank) and validation sharded over the ranks, batch i on rank
  /// i % world_size, as `cohex train`'s. nullptr: one process.
  void distribute(ProcessGroup* group);

 protected:
  explicit PretrainObjective(bool group_by_length) : group_by_length_(group_by_length) {}

  /// Reads the corpus for a model of `model_config` (whose vocabulary must hold the
  /// tokenizer's ids) and says where the weights came from (`fresh` describes a new model).
  void load_data(const PretrainConfig& config,
                 const PretrainInit& init,
                 bool resuming,
                 const model::DebertaV2Config& model_config,
                 const std::string& fresh);

  /// The validation's totals: `score(i)` gives batch i's `fields` numbers (sums and counts),
  /// called for this rank's batches only (batch i on rank i % world_size; all in one process);
  /// an all-reduce gives every rank every batch's numbers (each non-zero on one rank only, so
  /// exact), which are then added in batch order, as one process adds them, to the bit.
  std::vector<double> validation_totals(
      size_t fields, const std::function<std::vector<double>(size_t i)>& score) const;

  std::unique_ptr<PretrainData> data_;

 private:
  bool group_by_length_;
  ProcessGroup* group_ = nullptr;
};

/// The MLM head's cross entropy on hidden rows [chosen, hidden] against `targets` [chosen]
/// (mean, or sum with `sum`), with the logits [chosen, vocab] float32 and, with `sum`, how many
/// argmax predictions are right.
struct MlmScore {
  torch::Tensor logits;
  torch::Tensor loss;
  int64_t count = 0;
  int64_t correct = 0;
};
MlmScore mlm_score(model::DebertaV2ForMaskedLMImpl& model,
                   const torch::Tensor& hidden,
                   const torch::Tensor& targets,
                   bool bf16,
                   bool sum);

/// The number of parameter values of `module`.
int64_t parameter_count(torch::nn::Module& module);

/// UserError naming `source` when a model embeds fewer ids than the tokenizer produces.
void check_vocab_size(int64_t model_vocab,
                      int64_t tokenizer_ids,
                      const std::filesystem::path& source);

}  // namespace cohex::train
