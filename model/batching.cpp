#include "model/batching.h"

#include <algorithm>
#include <stdexcept>

namespace cohex::model {

Batch collate(const std::vector<const Encoding*>& encodings,
              long long pad_id,
              bool with_token_types) {
  if (encodings.empty()) throw std::invalid_argument("collate: no encodings");
  const int64_t rows = static_cast<int64_t>(encodings.size());
  int64_t cols = 0;
  for (const Encoding* e : encodings) {
    cols = std::max(cols, static_cast<int64_t>(e->input_ids.size()));
  }
  auto opts = torch::TensorOptions().dtype(torch::kInt64);
  Batch b;
  b.input_ids = torch::full({rows, cols}, static_cast<int64_t>(pad_id), opts);
  b.attention_mask = torch::zeros({rows, cols}, opts);
  if (with_token_types) b.token_type_ids = torch::zeros({rows, cols}, opts);
  auto ids = b.input_ids.accessor<int64_t, 2>();
  auto mask = b.attention_mask.accessor<int64_t, 2>();
  for (int64_t r = 0; r < rows; ++r) {
    const Encoding& e = *encodings[r];
    for (size_t c = 0; c < e.input_ids.size(); ++c) {
      ids[r][c] = e.input_ids[c];
      mask[r][c] = 1;
    }
    if (with_token_types) {
      auto types = b.token_type_ids.accessor<int64_t, 2>();
      for (size_t c = 0; c < e.token_type_ids.size() && c < e.input_ids.size(); ++c) {
        types[r][c] = e.token_type_ids[c];
      }
    }
  }
  return b;
}

}  // namespace cohex::model
