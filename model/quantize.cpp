#include "model/quantize.h"

#include <ATen/core/dispatch/Dispatcher.h>
#include <fmt/format.h>

#include <algorithm>

#include "core/error.h"
#include "core/strings.h"
#include "model/linear.h"

namespace cohex::model {

std::string quantize_name(Quantize mode) { return mode == Quantize::kInt8 ? "int8" : "none"; }

// c10 spells engines in capitals ("ONEDNN"); torch.backends.quantized.engine in lower case.
std::string engine_name(at::QEngine engine) { return lower(c10::toString(engine)); }

at::QEngine int8_engine(const std::vector<at::QEngine>& supported, const std::string& what) {
  for (at::QEngine want : {at::QEngine::ONEDNN, at::QEngine::FBGEMM, at::QEngine::QNNPACK}) {
    if (std::find(supported.begin(), supported.end(), want) != supported.end()) return want;
  }
  std::vector<std::string> found;
  for (at::QEngine e : supported) {
    if (e != at::QEngine::NoQEngine) found.push_back(engine_name(e));
  }
  throw UserError(fmt::format(
      "{}: this LibTorch has no quantized engine for int8 inference (it needs onednn, fbgemm or "
      "qnnpack; found {}); run without it (float32)",
      what, found.empty() ? std::string("none") : fmt::format("{}", fmt::join(found, ", "))));
}

namespace {

// quantized::linear_prepack(Tensor W, Tensor? B=None) -> LinearPackedParamsBase, boxed (see
// model/linear.cpp).
c10::IValue prepack(const torch::Tensor& qweight, const torch::Tensor& bias) {
  static const c10::OperatorHandle op =
      c10::Dispatcher::singleton().findSchemaOrThrow("quantized::linear_prepack", "");
  torch::jit::Stack stack{qweight, bias.defined() ? c10::IValue(bias) : c10::IValue()};
  op.callBoxed(&stack);
  return stack.back();
}

// The weight [out, in] as symmetric int8 per output row: scale = max |w| / 127 (a row of zeros
// gets a tiny scale, so it stays zero), zero point 0.
torch::Tensor quantize_rows(const torch::Tensor& weight) {
  const torch::Tensor w = weight.detach().to(torch::kFloat32).contiguous();
  const torch::Tensor scales =
      (w.abs().amax(/*dim=*/1) / 127.0).clamp_min(1e-12).to(torch::kFloat64);
  const torch::Tensor zero_points = torch::zeros({w.size(0)}, torch::kInt64);
  return torch::quantize_per_channel(w, scales, zero_points, /*axis=*/0, torch::kQInt8);
}

}  // namespace

QuantizeReport quantize_model(SequenceClassifierImpl& model, Quantize mode) {
  QuantizeReport report;
  if (mode == Quantize::kNone) return report;
  const at::QEngine engine =
      int8_engine(at::globalContext().supportedQEngines(), "--quantize int8");
  at::globalContext().setQEngine(engine);
  report.engine = engine_name(engine);
  torch::NoGradGuard no_grad;
  model.eval();
  for (const auto& module : model.modules(/*include_self=*/false)) {
    auto* linear = dynamic_cast<LinearImpl*>(module.get());
    if (linear == nullptr) continue;
    const torch::Tensor qweight = quantize_rows(linear->weight);
    report.max_weight_err = std::max(
        report.max_weight_err, (qweight.dequantize() - linear->weight).abs().max().item<double>());
    const torch::Tensor bias =
        linear->bias.defined() ? linear->bias.detach().to(torch::kFloat32) : torch::Tensor();
    linear->set_int8(prepack(qweight, bias));
    ++report.layers;
  }
  return report;
}

}  // namespace cohex::model
