#pragma once
// `cohex pretrain`: masked-language-model pre-training of a DeBERTa-v2/v3 encoder in
// the one training loop (train/loop.h). The output folders (best/, final/, every checkpoint)
// are Hugging Face DebertaV2ForMaskedLM folders, so `cohex train` takes any of them as
// model.init (the encoder's deberta.* weights load by name; the classification head is fresh).

#include <cstdint>
#include <filesystem>

#include "train/loop.h"
#include "train/pretrain_options.h"

namespace cohex::train {

/// What a finished pre-training run reports.
struct PretrainResult {
  std::filesystem::path output_dir;  // the run's folder
  std::filesystem::path best_dir;    // output_dir/best (lowest validation loss)
  std::filesystem::path final_dir;   // output_dir/final
  long long steps = 0;               // optimiser steps taken
  int64_t train_examples = 0;        // corpus examples per epoch
  int64_t train_tokens = 0;          // their tokens (special tokens included)
  double final_val_loss = 0.0;       // validation loss of the final model (MLM: masked-token
                                     // cross entropy; RTD: MLM + rtd_weight · RTD)
  double best_val_loss = 0.0;        // the best model's validation loss
  long long best_step = 0;           // the best model's step
};

/// Pre-trains as `config` says (objective.type "mlm", or "rtd": train/rtd.h). Writes in
/// config.output_dir what the training loop writes (train_log.jsonl, checkpoint-<step>/, best/,
/// final/, run_info.json; MLM validation lines carry
/// {"loss", "accuracy", "perplexity", "masked_tokens"}, RTD ones {"loss", "mlm_loss",
/// "mlm_accuracy", "rtd_loss", "rtd_accuracy", "replaced_share", "masked_tokens"}, RTD step
/// lines "mlm_loss" and "rtd_loss") and metrics.json {"steps",
/// "train_examples", "train_tokens", "final": {"step", "epoch", "val"}, "best": {...}}.
///
/// Masking: each optimiser step's masks come from a generator seeded by (train.seed, step)
/// (train/masking.h), so that --resume masks exactly as an uninterrupted run; validation masks
/// are drawn once, from train.seed, so that every validation scores the same task.
PretrainResult run_pretraining(const PretrainConfig& config, const RunOptions& run);

}  // namespace cohex::train
