#include "model/predict.h"

#include <fmt/format.h>

#include <algorithm>
#include <numeric>

#include "core/error.h"
#include "core/progress.h"
#include "model/batching.h"

namespace cohex::model {

int effective_max_length(const SequenceClassifierImpl& model, int requested) {
  const int64_t limit = model.max_input_length();
  if (limit <= 0 || (requested > 0 && requested <= limit)) return requested;
  // As Hugging Face's tokenizers truncate to model_max_length: a longer (or no) limit would
  // only fail inside the forward pass, with no pair named.
  fmt::print(stderr,
             "cohex: warning: {} exceeds the {} positions of this {} model "
             "(max_position_embeddings in its config.json); truncating pairs to {} tokens\n",
             requested == 0 ? std::string("no truncation (max length 0)")
                            : "max length " + std::to_string(requested),
             limit, model.config().model_type, limit);
  return static_cast<int>(limit);
}

std::vector<Prediction> predict(SequenceClassifierImpl& model,
                                const Tokenizer& tokenizer,
                                const std::vector<std::pair<std::string, std::string>>& pairs,
                                const PredictOptions& options) {
  if (options.batch_size <= 0) throw UserError("batch size must be positive");
  if (options.max_length < 0) throw UserError("max length must be 0 (none) or positive");
  const int max_length = effective_max_length(model, options.max_length);
  torch::NoGradGuard no_grad;
  model.eval();
  const auto& id2label = model.config().id2label;
  std::optional<std::vector<Coherence>> coherence;
  try {
    coherence = coherence_labels(model.config());
  } catch (const UserError&) {
    coherence.reset();  // labels without coherence names: predictions carry none
  }
  torch::Device device(torch::kCPU);
  for (const auto& p : model.parameters()) {
    device = p.device();
    break;
  }

  std::vector<Encoding> encodings;
  encodings.reserve(pairs.size());
  for (const auto& [premise, hypothesis] : pairs) {
    encodings.push_back(tokenizer.encode_pair(premise, hypothesis, max_length));
    if (options.poll && encodings.size() % options.batch_size == 0) options.poll();
  }
  // Longest first, so that similar lengths share a batch (little padding) and an out-of-memory
  // shows at once; stable, so that equal lengths keep their input order.
  std::vector<size_t> order(pairs.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&encodings](size_t a, size_t b) {
    return encodings[a].input_ids.size() > encodings[b].input_ids.size();
  });

  std::vector<Prediction> out(pairs.size());
  const long long pad = tokenizer.pad_id();
  Progress progress("predict", static_cast<long long>(pairs.size()));
  for (size_t start = 0; start < order.size(); start += options.batch_size) {
    size_t end = std::min(order.size(), start + static_cast<size_t>(options.batch_size));
    std::vector<const Encoding*> chunk;
    for (size_t k = start; k < end; ++k) chunk.push_back(&encodings[order[k]]);
    Batch batch = collate(chunk, pad, model.uses_token_type_ids());
    batch.input_ids = batch.input_ids.to(device);
    batch.attention_mask = batch.attention_mask.to(device);
    if (batch.token_type_ids.defined()) batch.token_type_ids = batch.token_type_ids.to(device);
    torch::Tensor logits = model.forward(batch).to(torch::kCPU, torch::kFloat32).contiguous();
    torch::Tensor probs = torch::softmax(logits, /*dim=*/1).contiguous();
    const long long n_labels = logits.size(1);
    if (n_labels != static_cast<long long>(id2label.size())) {
      throw std::logic_error("model returned " + std::to_string(n_labels) + " logits for " +
                             std::to_string(id2label.size()) + " labels");
    }
    for (size_t k = start; k < end; ++k) {
      Prediction& p = out[order[k]];
      const long long row = static_cast<long long>(k - start);
      const float* l = logits[row].data_ptr<float>();
      const float* q = probs[row].data_ptr<float>();
      p.logits.assign(l, l + n_labels);
      p.probs.assign(q, q + n_labels);
      p.label_index =
          static_cast<int>(std::max_element(p.logits.begin(), p.logits.end()) - p.logits.begin());
      p.label = id2label[p.label_index];
      if (coherence) p.coherence = (*coherence)[p.label_index];
    }
    progress.update(static_cast<long long>(end));
    if (options.poll) options.poll();
  }
  progress.finish();
  return out;
}

}  // namespace cohex::model
