#pragma once
// Building the model a run starts from: a Hugging Face folder (or a cohex checkpoint, which is
// one), or an architecture config for a random model, with the classification head mapped to
// coherence labels by name (paper Sec. IV-B: transfer from NLI).

#include <filesystem>
#include <memory>
#include <string>

#include "core/json_fields.h"
#include "model/classifier.h"
#include "model/tokenizer.h"
#include "model/weights.h"
#include "train/options.h"

namespace cohex::train {

/// The label names a fresh head gets, in output order: E, N, C as the NLI names.
extern const std::vector<std::string> kFreshHeadLabels;

/// A model ready to train, with its tokenizer and a line saying how its head was made.
struct InitializedModel {
  model::SequenceClassifier model;
  std::unique_ptr<model::Tokenizer> tokenizer;
  std::string note;  // e.g. "reused the NLI head of X by name (entailment, neutral, ...)"
};

/// Builds the starting model of `options` (torch's global generator should be seeded first:
/// fresh weights are drawn from it).
///
/// - `init` a folder: config.json + model.safetensors / pytorch_model.bin + tokenizer files
///   (Hugging Face, or a cohex checkpoint-<step>/, best/ or final/). If its id2label names one
///   each of entailment/neutral/contradiction (or E/N/C, any case) and the weights hold the
///   classification layer, that layer's rows are reused by name and reordered to entailment,
///   neutral, contradiction (keeping the checkpoint's own spelling of the names). Otherwise
///   (a base encoder, or another task's head) the output layer is freshly initialised with 3
///   rows named kFreshHeadLabels and `note` says so.
/// - `init` a .json file: an architecture config (config.json fields), randomly initialised
///   with a fresh head; the tokenizer comes from `options.tokenizer` or the file's folder.
/// `options.dropout` overrides hidden_dropout_prob and attention_probs_dropout_prob.
/// The resulting config carries `architectures` and consistent id2label/label2id, so that a
/// saved folder is what Transformers' AutoModelForSequenceClassification expects.
InitializedModel initialize_model(const ModelOptions& options);

/// The Transformers class name for a model_type ("deberta-v2" → DebertaV2ForSequenceClassification,
/// "bert" → BertForSequenceClassification, "roberta" → RobertaForSequenceClassification).
/// UserError for any other model_type.
std::string architecture_for(const std::string& model_type);

/// `config` made ready for saving as a Hugging Face folder: `architectures` set from model_type,
/// label2id rebuilt from id2label, and num_labels (if present) equal to the label count.
Json hf_ready_config(Json config);

/// A new classifier of `config` (create_classifier) holding `weights` (load_weights: missing
/// tensors are initialised, unexpected ones ignored; both listed in `report` when non-null).
/// `source` names the origin in errors.
model::SequenceClassifier build_classifier(const Json& config,
                                           const model::TensorMap& weights,
                                           const std::string& source,
                                           model::LoadReport* report = nullptr);

/// Loads a folder written by save_pretrained (a checkpoint, best/, final/ or an export) or any
/// Hugging Face folder: config.json, weights and tokenizer, with no change to the head. Weights
/// that lack a tensor of the model are a UserError; extra tensors are listed on stderr.
InitializedModel load_model_folder(const std::filesystem::path& dir);

}  // namespace cohex::train
