#pragma once
// The fine-tuning recipe as a typed config: `cohex train --config FILE.json [--set k=v ...]`.
//
// Defaults are the paper's recipe (Sec. IV-B: 3 epochs, learning rate 5e-5, batch size 8,
// weight decay 0.02, label smoothing 0.05, Adam) filled in with Hugging Face Trainer 4.28's
// defaults for everything the paper does not state (betas, epsilon, clipping, linear schedule).

#include <optional>
#include <string>
#include <vector>

#include "core/json_fields.h"
#include "train/option_table.h"

namespace cohex::train {

/// `model` section: what to start from.
struct ModelOptions {
  std::string init;               // HF model folder, cohex checkpoint, or architecture .json
  std::string tokenizer;          // tokenizer folder for an architecture .json ("" = its folder)
  std::optional<double> dropout;  // overrides hidden and attention dropout; nullopt keeps config's
  int max_length = 512;           // truncation length of a pair, special tokens included; 0 = none
  bool max_length_given = false;  // whether the config set max_length; when not, resolve_paths
                                  // lowers the default to the model's absolute positions
};

/// `data` section: split TSVs as written by `cohex split`.
struct DataOptions {
  std::string train;  // training pairs
  std::string val;    // validation pairs (evaluation and best-checkpoint selection)
  std::string test;   // optional test pairs ("" = none), scored for metrics.json only
  // Task types of the test scoring's `unseen` subset (Table IV); unset = the test file's split
  // folder record or the paper's three for the authors' files (data/unseen_tasks.h).
  std::optional<std::vector<std::string>> unseen_task_types;
};

/// How often to validate and checkpoint.
struct EvalEvery {
  bool epoch = true;    // at the end of every epoch (Hugging Face's evaluation_strategy "epoch")
  long long steps = 0;  // when !epoch: every `steps` optimiser steps, and after the last step
};

/// The learning-rate schedule's shape (transformers' SchedulerType; train/optimizer.h LrSchedule).
enum class ScheduleKind { kLinear, kConstant, kConstantWithWarmup, kCosine };

/// Which validation best/ keeps.
enum class SelectBest {
  kValMacroF1,  // the highest validation macro-F1
  kValLoss,     // the lowest validation loss
  kLast,        // the last validation
};

/// `train` section: the optimisation.
struct TrainOptions {
  int epochs = 3;                 // passes over the training data
  int batch_size = 8;             // pairs per optimiser step
  double learning_rate = 5e-5;    // peak learning rate (after warm-up)
  double weight_decay = 0.02;     // decoupled AdamW decay (paper; authors' script 0.01)
  double label_smoothing = 0.05;  // ε spread evenly over the classes
  long long warmup_steps = 0;     // linear warm-up from 0 to learning_rate
  ScheduleKind scheduler = ScheduleKind::kLinear;  // linear | constant | constant_with_warmup |
                                                   // cosine
  double adam_beta1 = 0.9;                         // Adam β1
  double adam_beta2 = 0.999;                       // Adam β2
  double adam_epsilon = 1e-8;                      // Adam ε (added to sqrt(v), not bias-corrected)
  double max_grad_norm = 1.0;                      // total-norm clipping threshold; 0 = no clipping
  bool shuffle = true;           // a seeded permutation per epoch; false = file order
  bool group_by_length = false;  // batches of similar length (Hugging Face's
                                 // group_by_length; train/data.h): less padding
  long long seed = 0;            // seeds head initialisation, dropout and shuffling
  int threads = 0;               // LibTorch intra-op threads; 0 = keep the process's
  bool bf16 = false;             // bf16 autocast of the matmuls in every forward
                                 // (Hugging Face's bf16=True on a CPU); false = fp32
  EvalEvery eval_every;          // "epoch" or a step count
  SelectBest select_best = SelectBest::kValMacroF1;  // val_macro_f1 (higher) | val_loss
                                                     // (lower) | last
  int keep_checkpoints = 1;      // newest checkpoint-<step>/ folders kept; 0 = all
  double dist_timeout_s = 1800;  // distributed runs (train/distributed.h): how long
                                 // a rendezvous or collective may wait for a rank
};

/// The whole config file.
struct TrainConfig {
  ModelOptions model;
  DataOptions data;
  TrainOptions train;
  std::string output_dir;  // where train_log.jsonl, checkpoints, best/, final/ go
};

/// The spellings of `TrainOptions::scheduler` (read and written: "linear", "constant",
/// "constant_with_warmup", "cosine").
extern const EnumNames<ScheduleKind> kSchedulers;

/// The spellings of `TrainOptions::select_best` ("val_macro_f1", "val_loss", "last").
extern const EnumNames<SelectBest> kSelectBest;

/// Reads a config document. Unknown keys (listing the valid ones), wrong types and out-of-range
/// values throw UserError naming `source`, the section and the key. Paths are taken as written
/// (see resolve_paths). Does not touch the filesystem.
TrainConfig parse_train_config(const Json& doc, const std::string& source);

/// Resolves data and model paths: a `coexp:REL` path is REL inside the authors' data folder
/// (find_coexp_dir(), e.g. `coexp:preprocessed/train.csv`); other relative paths are relative to
/// the working directory; all are then made absolute. Throws UserError naming the key and the
/// file when a data file or the init model does not exist. Then resolves model.max_length
/// (resolve_max_length).
void resolve_paths(TrainConfig* config, const std::string& source);

/// A model.max_length the config did not set follows the model: the default 512 is lowered to
/// the longest input the init's absolute position embeddings allow (e.g. 128 for a BERT with
/// max_position_embeddings 128), as Hugging Face's tokenizers truncate to model_max_length.
/// A value the config set is kept, so that one above the limit is refused by the trainer.
/// Models without absolute positions (DeBERTa-v3) keep 512. `m->init` must be resolved.
void resolve_max_length(ModelOptions* m);

/// A data file of a config: `coexp:REL` resolved (see resolve_paths), required to exist
/// (UserError "`where`: file not found: PATH"), made absolute.
std::string resolve_input_file(const std::string& path, const std::string& where);

/// A model section's init (must exist) and tokenizer (must be a folder when given), made
/// absolute; UserError naming `source` and the key otherwise.
void resolve_model_paths(ModelOptions* m, const std::string& source);

/// Reads `path`, applies `--set` overrides in order (core apply_override), parses and resolves
/// paths. `resolved` (if non-null) receives the final JSON document (overrides applied).
TrainConfig load_train_config(const std::string& path,
                              const std::vector<std::string>& overrides,
                              Json* resolved = nullptr);

/// Reads a `model` section into `m` (keys absent from `j` keep m's values). UserError naming
/// `where` and the key for unknown keys, wrong types and out-of-range values.
void parse_model_options(const Json& j, const std::string& where, ModelOptions* m);

/// Reads a `train` section into `t` (keys absent from `j` keep t's values, so a caller may
/// start from other defaults, as pre-training does). Errors as parse_model_options.
void parse_train_options(const Json& j, const std::string& where, TrainOptions* t);

/// A section with every field spelt out (defaults included).
Json to_json(const ModelOptions& m);
Json to_json(const TrainOptions& t);

/// The config with every field spelt out (defaults included), for run_info.json and for
/// checking that --resume continues the same run.
Json to_json(const TrainConfig& config);

/// The keys of the `model`, `data` and `train` sections (from the tables that parse and write
/// them), with the defaults of `train` (fine-tuning's, or default_pretrain_config()'s).
std::vector<ConfigKey> model_config_keys(const ModelOptions& defaults);
std::vector<ConfigKey> data_config_keys();
std::vector<ConfigKey> train_config_keys(const TrainOptions& defaults);

/// The reference of `cohex train`'s config file: every section's keys with type, default and
/// meaning (config_reference_markdown renders it).
std::vector<ConfigSection> train_config_reference();

}  // namespace cohex::train
