// Fuzz target: DeBERTa-v2/v3's SentencePiece model (spm.model, read by libsentencepiece through
// cohex's shim), with the special-token files every tokenizer reads (tokenizer_config.json,
// special_tokens_map.json, added_tokens.json), through load_tokenizer. The input holds the files in
// that order, separated as fuzz_util.h's kFileSeparator says.

#include "fuzz/tokenizer_target.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  cohex::fuzz::fuzz_tokenizer("deberta-v2", {"spm.model"}, data, size);
  return 0;
}
