#pragma once
// Int8 dynamic quantization of a classifier's Linear layers for inference (what PyTorch's
// torch.ao.quantization.quantize_dynamic does for nn.Linear), with LibTorch's quantized ops.

#include <c10/core/QEngine.h>

#include <string>
#include <vector>

#include "model/classifier.h"

namespace cohex::model {

/// How inference runs the Linear layers.
enum class Quantize {
  kNone,  // float32, as trained
  kInt8,  // int8 weights (per output channel), uint8 activations quantized per batch at run time
};

/// "none" or "int8".
std::string quantize_name(Quantize mode);

/// The quantized engine int8 inference uses, from `supported` (what this LibTorch has:
/// at::globalContext().supportedQEngines()): oneDNN (x86; VNNI where the CPU has it), else FBGEMM,
/// else QNNPACK (ARM; portable but slow on x86). UserError naming the engines found (and
/// `what`, e.g. "--quantize int8") when there is none of them.
at::QEngine int8_engine(const std::vector<at::QEngine>& supported, const std::string& what);

/// The engine's name as LibTorch spells it ("onednn", "fbgemm", "qnnpack", ...).
std::string engine_name(at::QEngine engine);

/// What quantize_model did.
struct QuantizeReport {
  int layers = 0;             // Linear layers given int8 weights
  std::string engine;         // the quantized engine ("" for Quantize::kNone)
  double max_weight_err = 0;  // the largest |w - dequantized w| over every layer's weights
};

/// Quantize::kInt8: gives every model::Linear of `model` (the encoder's projections and
/// feed-forward layers, the pooler and the classifier) an int8 copy of its weight: symmetric,
/// per output row (scale = max |w| / 127), packed for the engine int8_engine picks, which
/// becomes LibTorch's process-wide quantized engine. The float32 parameters stay as loaded (the
/// same names and values; saving or exporting the model writes them), only forward changes. The
/// model is put in eval() mode. Quantize::kNone: nothing. UserError when no engine exists.
QuantizeReport quantize_model(SequenceClassifierImpl& model, Quantize mode);

}  // namespace cohex::model
