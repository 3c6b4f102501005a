#pragma once
// Batched inference of a sequence-pair classifier.

#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "core/labels.h"
#include "model/classifier.h"
#include "model/tokenizer.h"

namespace cohex::model {

/// Options for predict.
struct PredictOptions {
  int batch_size = 32;         // pairs per forward pass (> 0)
  int max_length = 512;        // longest_first truncation length, special tokens included (0: none)
  std::function<void()> poll;  // called between batches (of tokenisation, then of forward
                               // passes) when set; it may throw to stop (the Python module's
                               // Ctrl-C check)
};

/// The model's output for one pair.
struct Prediction {
  std::vector<float> logits;           // in the model's label order (config().id2label)
  std::vector<float> probs;            // softmax of logits
  int label_index = 0;                 // argmax of logits (the first on ties)
  std::string label;                   // id2label[label_index]
  std::optional<Coherence> coherence;  // label mapped by name; nullopt if the labels don't map
};

/// The truncation length to use with `model`: `requested` (0 = none) when the model can embed
/// it, else the model's max_input_length(), with a warning on stderr naming both.
int effective_max_length(const SequenceClassifierImpl& model, int requested);

/// Classifies (premise, hypothesis) pairs: tokenises each (truncated to max_length), runs the
/// model without autograd in eval() mode, in batches of pairs of similar length (sorted by
/// length, each batch padded to its own longest), on the device of the model's parameters.
/// Results are in input order. Shows a progress bar on stderr (see Progress).
std::vector<Prediction> predict(SequenceClassifierImpl& model,
                                const Tokenizer& tokenizer,
                                const std::vector<std::pair<std::string, std::string>>& pairs,
                                const PredictOptions& options = {});

}  // namespace cohex::model
