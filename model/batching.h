#pragma once
// Turning tokenised pairs into padded model batches.

#include <vector>

#include "model/classifier.h"
#include "model/tokenizer.h"

namespace cohex::model {

/// Pads `encodings` on the right to the longest one, as Hugging Face's tokenizer.pad does with
/// padding_side "right": input_ids filled with `pad_id`, attention_mask 1 on tokens and 0 on
/// padding, token_type_ids (only when `with_token_types`; else left undefined) filled with 0.
/// Tensors are int64 [batch, longest] on the CPU. An empty list is an error
/// (std::invalid_argument).
Batch collate(const std::vector<const Encoding*>& encodings,
              long long pad_id,
              bool with_token_types);

}  // namespace cohex::model
