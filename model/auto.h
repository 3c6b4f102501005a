#pragma once
// Architecture dispatch on config.json's model_type, loading and saving Hugging Face folders.

#include <filesystem>
#include <memory>
#include <optional>

#include "model/classifier.h"
#include "model/quantize.h"
#include "model/tokenizer.h"
#include "model/weights.h"

namespace cohex::model {

/// Builds a randomly initialised classifier (Hugging Face's init) from a config.json object.
/// Dispatches on model_type ("deberta-v2", "bert", "roberta"); an unknown model_type or an
/// unsupported config field is a UserError naming `source` and the field.
SequenceClassifier create_classifier(const Json& config, const std::string& source);

/// The longest input the classifier of `config` embeds (SequenceClassifierImpl's
/// max_input_length; 0 when unlimited), read from the config without building the model.
/// Errors as create_classifier.
int64_t max_input_length_of(const Json& config, const std::string& source);

/// Options for load_pretrained.
struct LoadOptions {
  std::optional<double> dropout;  // overrides hidden/attention dropout; nullopt keeps config's
  bool quiet = false;             // suppress the missing/unexpected-keys warnings
  Quantize quantize = Quantize::kNone;  // kInt8: Linear layers int8 for inference (quantize_model)
};

/// A model folder loaded into memory.
struct LoadedModel {
  SequenceClassifier model;
  std::unique_ptr<Tokenizer> tokenizer;
  LoadReport report;  // keys the weights lacked / had extra
};

/// Loads a Hugging Face model folder: config.json, weights (model.safetensors or
/// pytorch_model.bin), tokenizer files. Errors name the folder and the file. The model is in
/// eval() mode; with options.quantize = kInt8 its Linear layers run int8 (quantize_model: the
/// weights stay as read, an int8 copy of each is made here), UserError when no engine exists.
LoadedModel load_pretrained(const std::filesystem::path& dir, const LoadOptions& options = {});

/// Writes a Hugging Face-format folder atomically: config.json (the model's config,
/// with its id2label/label2id), model.safetensors and the tokenizer files.
void save_pretrained(SequenceClassifierImpl& model,
                     const Tokenizer& tokenizer,
                     const std::filesystem::path& dir);

/// What save_pretrained writes besides the weights (config.json and the tokenizer files), into
/// the existing folder `dir`: for writers of other weight formats (train/export.h).
void write_config_and_tokenizer(SequenceClassifierImpl& model,
                                const Tokenizer& tokenizer,
                                const std::filesystem::path& dir);

}  // namespace cohex::model
