#pragma once
// `cohex pretrain --config FILE.json` as a typed config: self-supervised
// pre-training of a DeBERTa-v2/v3 encoder from random initialisation, in the one training loop.
//
//   {"model": {"init": "vocab/config.json", "max_length": 128},
//    "corpus": {"files": ["data/generated.json", "coexp:preprocessed/train.csv"]},
//    "objective": {"type": "mlm", "mask_probability": 0.15},
//    "train": {"epochs": 3, "batch_size": 32, "learning_rate": 5e-4},
//    "output_dir": "runs/pretrain"}

#include <string>
#include <vector>

#include "core/json_fields.h"
#include "train/masking.h"
#include "train/options.h"

namespace cohex::train {

/// `corpus` section: what the model reads (train/corpus.h formats).
struct CorpusOptions {
  std::vector<std::string> files;               // training corpus files, in order
  std::vector<std::string> val_files;           // validation corpus; empty = held out of files
  double val_fraction = 0.02;                   // without val_files: every round(1 / this)-th
                                                // example of `files` is held out for validation
  int max_val_examples = 1000;                  // validation examples kept at most
  std::vector<std::string> exclude_task_types;  // refused in pair files; default: the paper's
                                                // unseen three (make salad, warm water, store egg)
};

/// What a pre-training run learns.
enum class PretrainObjectiveType {
  kMlm,  // "mlm": masked language modelling (BERT's 80/10/10)
  kRtd,  // "rtd": DeBERTa-v3's replaced token detection (a generator trained with MLM, a
         // discriminator spotting its replacements, gradient-disentangled embedding sharing)
};

/// `objective` section: what the model learns.
struct PretrainObjectiveOptions {
  PretrainObjectiveType type = PretrainObjectiveType::kMlm;
  MaskingOptions masking;    // keys mask_probability, whole_word, replace_mask, replace_random
                             // (rtd defaults to every chosen token [MASK], as DeBERTa's RTD task)
  double rtd_weight = 50.0;  // rtd: λ of loss = MLM + λ·RTD (ELECTRA's and DeBERTa-v3's 50)
  Json generator = Json::object();  // rtd: config.json keys of the generator that differ from
                                    // the discriminator's; default half its layers
};

/// The whole config file.
struct PretrainConfig {
  ModelOptions model;                  // init: architecture .json (random weights) or an MLM folder
  CorpusOptions corpus;                // the texts
  PretrainObjectiveOptions objective;  // the loss
  TrainOptions train;                  // the optimisation (pre-training defaults, see below)
  std::string output_dir;              // where train_log.jsonl, checkpoints, best/, final/ go
};

/// The defaults of a pre-training run where they differ from fine-tuning's: model.max_length
/// 128, train.batch_size 32, learning_rate 5e-4, weight_decay 0.01, epochs 1, select_best
/// val_loss.
PretrainConfig default_pretrain_config();

/// The spellings of `objective.type` ("mlm", "rtd").
extern const EnumNames<PretrainObjectiveType> kPretrainObjectives;

/// Reads a config document (unknown keys, wrong types and out-of-range values are UserErrors
/// naming `source`, the section and the key; train.label_smoothing must be 0 and
/// train.select_best val_loss or last). Paths are taken as written.
PretrainConfig parse_pretrain_config(const Json& doc, const std::string& source);

/// Reads `path`, applies `--set` overrides, parses, then resolves paths as train's
/// resolve_paths does (coexp:REL, absolute; corpus files and the init must exist).
PretrainConfig load_pretrain_config(const std::string& path,
                                    const std::vector<std::string>& overrides);

/// The config with every field spelt out, for run_info.json and --resume.
Json to_json(const PretrainConfig& config);

/// The reference of `cohex pretrain`'s config file (pre-training's defaults; see
/// config_reference_markdown).
std::vector<ConfigSection> pretrain_config_reference();

}  // namespace cohex::train
