#pragma once
// A sequence classifier as an ONNX model (model.onnx) that ONNX Runtime runs: the graph of the
// eval-mode forward pass that cohex's own modules compute (model/bert.h, model/roberta.h,
// model/deberta_v2.h), built op by op from the model's config and weights, written with the
// protobuf encoder of model/onnx_proto.h. No Python and no tracing is involved.
//
// The graph's interface is the one Hugging Face Optimum's exports have, so loaders written for
// those (onnxruntime, Transformers.js, Optimum's ORTModelForSequenceClassification) read it:
//   inputs  input_ids, attention_mask [batch, sequence] int64, and token_type_ids likewise
//           where the model reads token types (BERT; DeBERTa with type_vocab_size > 0; not
//           RoBERTa), with symbolic ("batch", "sequence") axes;
//   output  logits [batch, num_labels] float32, in config.json's id2label order.
// Weights keep their state-dict names and shapes (a Linear's weight is [out, in], transposed
// in the graph by a Transpose node that ONNX Runtime folds at load time).

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "model/classifier.h"

namespace cohex::model {

/// The ONNX opset the graph uses: 17, whose LayerNormalization keeps each LayerNorm one node
/// (ONNX >= 1.12, ONNX Runtime >= 1.12). The file's IR version is 8 (ONNX 1.12's).
constexpr int64_t kOnnxOpset = 17;

/// How the graph stores its weights.
struct OnnxExportOptions {
  /// Weights as float16 initializers, each cast to float32 in the graph: half the file, the
  /// same float32 arithmetic on the weights rounded to float16 (not a float16 graph).
  bool fp16_weights = false;
  /// Every weight of 1 KiB or more in a second file beside the model (ONNX's external data:
  /// model.onnx_data for model.onnx), as Optimum writes large models. write_onnx chooses it by
  /// itself for weights over protobuf's 2 GB, which one ONNX file cannot hold.
  bool external_data = false;
};

/// The files of one ONNX model.
struct OnnxFiles {
  std::string model;          // the serialised ModelProto
  std::string data_location;  // the external data file's name beside it; empty: none
  std::string data;           // that file's bytes
};

/// The serialised ModelProto of `model` (BERT, RoBERTa or DeBERTa-v2/v3 sequence classifier)
/// in eval mode: dropout is the identity, and, as in cohex's encode_for_head, the last layer
/// computes the first token only (the head reads nothing else). DeBERTa's relative positions
/// are computed in the graph from the sequence length: the distance q - k of every pair,
/// clipped to the span beyond which the log-bucketed, clamped row index no longer changes,
/// looks its c2p / p2c row up in a table built by cohex's own make_log_bucket_position, so the
/// rows match cohex's float32 bucketing exactly at any length. UserError for what the graph
/// cannot express (an activation other than gelu, gelu_new / gelu_pytorch_tanh, relu, tanh,
/// sigmoid, silu / swish or linear; inline weights over protobuf's 2 GB); std::invalid_argument for
/// a model that is none of the three architectures.
/// With options.external_data the weights of 1 KiB or more are in OnnxFiles::data, named
/// `data_location` in the graph (relative to the model file).
OnnxFiles onnx_model_files(const SequenceClassifierImpl& model,
                           const OnnxExportOptions& options = {},
                           const std::string& data_location = "model.onnx_data");

/// onnx_model_files(model, options).model with every weight inline (options.external_data
/// must be false: std::invalid_argument otherwise).
std::string onnx_model_bytes(const SequenceClassifierImpl& model,
                             const OnnxExportOptions& options = {});

/// Writes the model to `path` and, with external data (asked for, or chosen because the
/// weights exceed 2 GB), its data to `<path's file name>_data` beside it, each atomically
/// (write_file_atomic), the data first. Returns the files written.
std::vector<std::filesystem::path> write_onnx(const SequenceClassifierImpl& model,
                                              const std::filesystem::path& path,
                                              const OnnxExportOptions& options = {});

}  // namespace cohex::model
