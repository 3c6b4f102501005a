#include "model/deberta_v3_vocab.h"

#include <fmt/format.h>

#include "core/error.h"
#include "core/file_util.h"
#include "core/json_fields.h"
#include "model/sentencepiece.h"

namespace cohex::model {
namespace fs = std::filesystem;

namespace {

// The special tokens of microsoft/deberta-v3-base's tokenizer files.
OrderedJson special_tokens_map() {
  return {{"bos_token", "[CLS]"},   {"cls_token", "[CLS]"}, {"eos_token", "[SEP]"},
          {"mask_token", "[MASK]"}, {"pad_token", "[PAD]"}, {"sep_token", "[SEP]"},
          {"unk_token", "[UNK]"}};
}

}  // namespace

DebertaV3Vocab train_deberta_v3_vocab(const std::vector<std::string>& texts,
                                      const fs::path& dir,
                                      const DebertaV3VocabOptions& options) {
  if (options.vocab_size < 8) {
    throw UserError(fmt::format("vocab_size {} is too small (at least 8)", options.vocab_size));
  }
  if (options.model_type != "unigram" && options.model_type != "bpe") {
    throw UserError("vocabulary model_type \"" + options.model_type +
                    "\" is not supported (expected unigram or bpe)");
  }
  // SentencePiece reads sentences from a file, one per line; line breaks inside a text would
  // split it, so they become spaces (SentencePiece folds whitespace anyway).
  std::string corpus;
  DebertaV3Vocab out;
  for (const std::string& t : texts) {
    if (t.empty()) continue;
    std::string line = t;
    for (char& c : line) {
      if (c == '\n' || c == '\r') c = ' ';
    }
    corpus += line;
    corpus += '\n';
    ++out.sentences;
  }
  if (out.sentences == 0) throw UserError(dir.string() + ": no text to train a vocabulary on");
  fs::create_directories(dir);
  const fs::path input = temp_sibling(dir / "corpus.txt");
  write_file_atomic(input, corpus);
  const std::string flags = fmt::format(
      "--input={} --model_prefix={} --vocab_size={} --hard_vocab_limit=false --model_type={} "
      "--character_coverage=1.0 --pad_id=0 --pad_piece=[PAD] --bos_id=1 --bos_piece=[CLS] "
      "--eos_id=2 --eos_piece=[SEP] --unk_id=3 --unk_piece=[UNK] --num_threads=1 "
      "--max_sentence_length=16384 --minloglevel=2",
      input.string(), (dir / "spm").string(), options.vocab_size, options.model_type);
  try {
    SentencePiece::train(flags);
  } catch (...) {
    std::error_code ec;
    fs::remove(input, ec);
    throw;
  }
  std::error_code ec;
  fs::remove(input, ec);

  SentencePiece spm(dir / "spm.model");
  // The ids DeBERTa-v3's embeddings assume; a SentencePiece that ignored a flag would shift them.
  const char* expected[] = {"[PAD]", "[CLS]", "[SEP]", "[UNK]"};
  for (int id = 0; id < 4; ++id) {
    if (spm.id_to_piece(id) != expected[id]) {
      throw UserError(fmt::format("{}: piece {} is \"{}\", expected {}",
                                  (dir / "spm.model").string(), id, spm.id_to_piece(id),
                                  expected[id]));
    }
  }
  out.pieces = spm.piece_size();
  out.mask_id = out.pieces;
  out.size = out.pieces + 1;

  OrderedJson config = special_tokens_map();
  config["do_lower_case"] = options.lower_case;
  config["split_by_punct"] = false;
  config["sp_model_kwargs"] = OrderedJson::object();
  config["tokenizer_class"] = "DebertaV2Tokenizer";
  write_file_atomic(dir / "tokenizer_config.json", config.dump(2) + "\n");
  write_file_atomic(dir / "special_tokens_map.json", special_tokens_map().dump(2) + "\n");
  return out;
}

}  // namespace cohex::model
