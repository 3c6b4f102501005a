#include "train/data.h"

#include <fmt/format.h>

#include <algorithm>
#include <random>

#include "core/error.h"
#include "data/pairs.h"
#include "model/batching.h"

namespace cohex::train {

std::vector<int64_t> output_index_by_coherence(const model::ClassifierConfig& config,
                                               const std::string& source) {
  std::vector<int64_t> index(kNumCoherence, -1);
  bool ok = config.id2label.size() == static_cast<size_t>(kNumCoherence);
  for (size_t i = 0; ok && i < config.id2label.size(); ++i) {
    auto c = coherence_from_label_name(config.id2label[i]);
    if (!c || index[static_cast<int>(*c)] != -1) {
      ok = false;
      break;
    }
    index[static_cast<int>(*c)] = static_cast<int64_t>(i);
  }
  if (!ok) {
    std::string names;
    for (const auto& n : config.id2label) names += (names.empty() ? "" : ", ") + n;
    throw UserError(
        fmt::format("{}: the model's labels [{}] are not one each of "
                    "entailment/neutral/contradiction (or E/N/C)",
                    source, names));
  }
  return index;
}

EncodedSplit encode_split(const std::string& path,
                          const model::Tokenizer& tokenizer,
                          const std::vector<int64_t>& output_index,
                          int max_length,
                          bool allow_empty) {
  EncodedSplit split;
  split.source = path;
  split.rows = data::read_pairs_file(path);
  if (split.rows.empty() && !allow_empty) throw UserError(path + ": the split has no rows");
  split.encodings.reserve(split.rows.size());
  for (size_t i = 0; i < split.rows.size(); ++i) {
    const PairRecord& r = split.rows[i];
    auto c = parse_coherence(r.label);
    if (!c) {
      // Line numbers count the header as line 1 (rows holding newlines make this approximate).
      throw UserError(
          fmt::format("{}: row {} (task_id {}): field \"label\" must be one of E, N, "
                      "C, got \"{}\"",
                      path, i + 2, r.task_id, r.label));
    }
    split.gold.push_back(*c);
    split.targets.push_back(output_index[static_cast<int>(*c)]);
    split.encodings.push_back(tokenizer.encode_pair(r.premise, r.hypothesis, max_length));
  }
  return split;
}

LabelledBatch make_batch(const EncodedSplit& split,
                         const std::vector<int64_t>& indices,
                         long long pad_id,
                         bool with_token_types) {
  std::vector<const model::Encoding*> encodings;
  std::vector<int64_t> targets;
  encodings.reserve(indices.size());
  for (int64_t i : indices) {
    encodings.push_back(&split.encodings[static_cast<size_t>(i)]);
    targets.push_back(split.targets[static_cast<size_t>(i)]);
  }
  LabelledBatch b;
  b.inputs = model::collate(encodings, pad_id, with_token_types);
  b.targets = torch::tensor(targets, torch::kInt64);
  return b;
}

std::vector<int64_t> group_by_length(std::vector<int64_t> order,
                                     const std::vector<int64_t>& lengths,
                                     int64_t batch_size) {
  const auto n = static_cast<int64_t>(order.size());
  if (n == 0) return order;
  const auto length = [&](int64_t row) { return lengths[static_cast<size_t>(row)]; };
  const int64_t mult = std::max<int64_t>(1, std::min<int64_t>(n / (4 * batch_size), 50));
  const int64_t mega = mult * batch_size;
  int64_t longest_at = 0;  // position (a mega-batch's first) of the longest row
  for (int64_t start = 0; start < n; start += mega) {
    const auto first = order.begin() + start;
    const auto last = order.begin() + std::min(n, start + mega);
    std::stable_sort(first, last, [&](int64_t a, int64_t b) { return length(a) > length(b); });
    if (length(*first) > length(order[static_cast<size_t>(longest_at)])) longest_at = start;
  }
  std::swap(order[0], order[static_cast<size_t>(longest_at)]);
  return order;
}

std::vector<int64_t> group_by_length(std::vector<int64_t> order,
                                     const EncodedSplit& split,
                                     int64_t batch_size) {
  std::vector<int64_t> lengths;
  lengths.reserve(split.size());
  for (const auto& e : split.encodings) lengths.push_back(static_cast<int64_t>(e.input_ids.size()));
  return group_by_length(std::move(order), lengths, batch_size);
}

std::vector<int64_t> epoch_order(int64_t n, bool shuffle, uint64_t seed, int64_t epoch) {
  std::vector<int64_t> order(static_cast<size_t>(n));
  for (int64_t i = 0; i < n; ++i) order[static_cast<size_t>(i)] = i;
  if (!shuffle || n < 2) return order;
  std::seed_seq seq{static_cast<uint32_t>(seed & 0xffffffffu), static_cast<uint32_t>(seed >> 32),
                    static_cast<uint32_t>(epoch)};
  std::mt19937_64 engine(seq);
  for (int64_t i = n - 1; i > 0; --i) {
    const uint64_t range = static_cast<uint64_t>(i) + 1;
    // 2^64 mod range: the top `rem` values of the 64-bit output are rejected, so that the
    // accepted ones are a whole number of copies of [0, range) and every j is equally likely.
    const uint64_t rem = (UINT64_MAX % range + 1) % range;
    uint64_t draw;
    do {
      draw = engine();
    } while (rem != 0 && draw > UINT64_MAX - rem);
    const auto j = static_cast<int64_t>(draw % range);
    std::swap(order[static_cast<size_t>(i)], order[static_cast<size_t>(j)]);
  }
  return order;
}

int64_t batches_per_epoch(int64_t n, int64_t batch_size) {
  return (n + batch_size - 1) / batch_size;
}

}  // namespace cohex::train
