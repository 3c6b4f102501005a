#pragma once
// Training and evaluation data: split-TSV rows tokenised once, labels mapped to the model's
// output rows by name, batches padded to their own longest pair, and the epoch order.

#include <cstdint>
#include <string>
#include <vector>

#include "core/labels.h"
#include "core/pair_record.h"
#include "model/classifier.h"
#include "model/tokenizer.h"

namespace cohex::train {

/// A split tokenised for one model.
struct EncodedSplit {
  std::string source;                      // the file, for messages
  std::vector<PairRecord> rows;            // the rows, in file order
  std::vector<model::Encoding> encodings;  // one per row
  std::vector<Coherence> gold;             // the row's label
  std::vector<int64_t> targets;            // the model's output index of that label

  size_t size() const { return rows.size(); }
};

/// For each coherence label (indexed by Coherence: C, E, N) the model's output index, found by
/// label name (entailment→E, neutral→N, contradiction→C; E/N/C themselves). Throws UserError
/// naming `source` when the model's labels are not exactly one each of E, N and C.
std::vector<int64_t> output_index_by_coherence(const model::ClassifierConfig& config,
                                               const std::string& source);

/// Reads labelled pairs of any kind data::read_pairs_file takes, chosen by content (a split
/// TSV, pairs JSON Lines, or a datagen triplets file as a JSON array or JSON Lines: its pairs)
/// and tokenises every pair (`max_length` as Tokenizer::encode_pair). A row
/// whose label is not E/N/C is a UserError naming the file and line. An empty file is an error
/// when `allow_empty` is false.
EncodedSplit encode_split(const std::string& path,
                          const model::Tokenizer& tokenizer,
                          const std::vector<int64_t>& output_index,
                          int max_length,
                          bool allow_empty);

/// The batch of rows `indices` of `split`: padded to the longest of them (model/batching.h
/// collate) with its targets [batch] int64.
struct LabelledBatch {
  model::Batch inputs;    // [batch, seq] tensors
  torch::Tensor targets;  // [batch] int64 output indices
};
LabelledBatch make_batch(const EncodedSplit& split,
                         const std::vector<int64_t>& indices,
                         long long pad_id,
                         bool with_token_types);

/// The order in which epoch `epoch` (0-based) visits `n` rows.
///
/// shuffle false: 0, 1, …, n−1 (file order, every epoch).
/// shuffle true: a Fisher–Yates shuffle (from the last index down, j uniform in [0, i]) driven
/// by std::mt19937_64 seeded with std::seed_seq{seed low 32 bits, seed high 32 bits, epoch};
/// j is drawn by rejection from the 64-bit output (values ≥ the largest multiple of i+1 are
/// redrawn, then taken modulo i+1), so the permutation is defined by the C++ standard alone and
/// is the same on every platform and library. It is a function of (seed, epoch) only, which is
/// what makes resumption at any data position exact.
std::vector<int64_t> epoch_order(int64_t n, bool shuffle, uint64_t seed, int64_t epoch);

/// Hugging Face's group_by_length (LengthGroupedSampler, transformers 4.28) applied to an epoch
/// order: the order is cut into mega-batches of m·batch_size rows, m = min(n / (4·batch_size),
/// 50) and at least 1; each mega-batch is sorted by pair length, longest first (stable); then
/// the first row of the first mega-batch and the longest row of all swap places, so that the
/// first batch is the longest (an out-of-memory shows at once). Consecutive batch_size rows of
/// the result are then batches of similar length that pad little.
std::vector<int64_t> group_by_length(std::vector<int64_t> order,
                                     const EncodedSplit& split,
                                     int64_t batch_size);

/// group_by_length with the rows' lengths given directly (`lengths[row]`, e.g. a pre-training
/// corpus's examples).
std::vector<int64_t> group_by_length(std::vector<int64_t> order,
                                     const std::vector<int64_t>& lengths,
                                     int64_t batch_size);

/// The number of batches of an epoch (the last one may be short, as a DataLoader with
/// drop_last=False).
int64_t batches_per_epoch(int64_t n, int64_t batch_size);

}  // namespace cohex::train
