#pragma once
// Training a DeBERTa-v3-style SentencePiece vocabulary from text, for models built from scratch
// (the quickstart): the released DeBERTa-v3 spm.model is a unigram model with
// [PAD]=0, [CLS]=1, [SEP]=2, [UNK]=3, and [MASK] is added by the tokenizer after the vocabulary.

#include <filesystem>
#include <string>
#include <vector>

namespace cohex::model {

/// Settings of the vocabulary.
struct DebertaV3VocabOptions {
  int vocab_size = 1000;               // pieces wanted; a soft limit, so a small corpus may give
                                       // fewer (SentencePiece's hard_vocab_limit=false)
  std::string model_type = "unigram";  // SentencePiece algorithm (DeBERTa-v3's is unigram)
  bool lower_case = false;             // tokenizer_config.json do_lower_case (v3: false)
};

/// What was written.
struct DebertaV3Vocab {
  int pieces = 0;           // SentencePiece pieces ([PAD], [CLS], [SEP], [UNK] included)
  long long size = 0;       // tokenizer size: pieces + [MASK] (the embedding rows needed)
  long long mask_id = 0;    // the id [MASK] gets (= pieces)
  long long sentences = 0;  // training sentences used
};

/// Trains a SentencePiece model on `texts` (one sentence each; empty ones skipped) and writes
/// into `dir` (created if needed): spm.model, spm.vocab, tokenizer_config.json and
/// special_tokens_map.json as in a released DeBERTa-v3 folder, so that DebertaV2Tokenizer loads
/// it. Training is single-threaded, so the same texts give the same model. Throws UserError
/// when there is no text or SentencePiece fails (its message included).
DebertaV3Vocab train_deberta_v3_vocab(const std::vector<std::string>& texts,
                                      const std::filesystem::path& dir,
                                      const DebertaV3VocabOptions& options = {});

}  // namespace cohex::model
