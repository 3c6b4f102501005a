#pragma once
// The body the tokenizer fuzz targets share: the input is a model folder's tokenizer files
// (fuzz_util.h write_parts), config.json names the architecture, load_tokenizer reads the folder
// as every command does, and a loaded tokenizer must encode sentence pairs.
// Invariant: a UserError naming the folder, or a tokenizer whose encodings are consistent
// (one id and one segment per token, no more tokens than max_length, ids >= 0).

#include <fstream>
#include <string>
#include <vector>

#include "fuzz/fuzz_util.h"
#include "model/tokenizer.h"

namespace cohex::fuzz {

// `vocabulary`: the tokenizer's own files, which come first in the input; the special-token files
// every tokenizer reads follow.
inline void fuzz_tokenizer(const std::string& model_type,
                           std::vector<std::string> vocabulary,
                           const uint8_t* data,
                           size_t size) {
  for (const char* name :
       {"tokenizer_config.json", "special_tokens_map.json", "added_tokens.json"}) {
    vocabulary.push_back(name);
  }
  const std::filesystem::path dir = write_parts(vocabulary, data, size);
  std::ofstream(dir / "config.json") << "{\"model_type\": \"" << model_type << "\"}\n";
  accepted(dir.string(), [&] {
    const auto tokenizer = model::load_tokenizer(dir);
    const std::pair<const char*, const char*> pairs[] = {
        {"The robot dropped the cup. It was full!", "The cup fell; the gripper was open."},
        {"Caf\xc3\xa9 \xe2\x80\x93 na\xc3\xafve \xf0\x9f\xa4\x96 [SEP] <s> [MASK]", ""},
        {"", "  \t\n "}};
    for (const auto& [first, second] : pairs) {
      for (int max_length : {0, 3, 16}) {
        const model::Encoding e = tokenizer->encode_pair(first, second, max_length);
        check(e.tokens.size() == e.input_ids.size() && e.tokens.size() == e.token_type_ids.size(),
              "an encoding whose tokens, ids and segments differ in number");
        // Special tokens alone may exceed a tiny budget, as in Hugging Face.
        check(max_length < 16 || e.tokens.size() <= static_cast<size_t>(max_length),
              "an encoding longer than max_length");
        for (long long id : e.input_ids) check(id >= 0, "a negative token id");
      }
    }
    check(tokenizer->pad_id() >= 0, "a negative pad id");
  });
}

}  // namespace cohex::fuzz
