// `cohex vocab`: a DeBERTa-v3-style SentencePiece vocabulary from corpus files
// (train/corpus.h build_vocabulary), the first step of pre-training from scratch.

#include <fmt/format.h>

#include <memory>
#include <string>
#include <vector>

#include "cli/commands.h"
#include "data/pairs.h"
#include "train/corpus.h"

namespace cohex::cli {

void add_vocab_command(CLI::App& app) {
  auto opts = std::make_shared<train::VocabOptions>();
  opts->excluded_task_types = data::kPaperUnseenTaskTypes;
  auto* sub = app.add_subcommand(
      "vocab",
      "Train a DeBERTa-v3-style SentencePiece vocabulary (unigram; [PAD] [CLS] [SEP] [UNK], "
      "[MASK] after) on corpus files and write spm.model and the tokenizer files to --out "
      "(with --architecture also config.json, making --out a model.init for pretrain/train)");
  sub->add_option("--input", opts->inputs,
                  "corpus file (repeatable): .txt a text per line, .jsonl {\"text\", "
                  "\"text_pair\"}, .json a cohex dataset, .csv/.tsv a split file")
      ->required();
  sub->add_option("--out", opts->out, "the vocabulary folder to write")->required();
  sub->add_option("--vocab-size", opts->vocab_size,
                  "SentencePiece pieces wanted (a soft limit: a small corpus may give fewer)")
      ->capture_default_str()
      ->check(number_in_range(8, 1000000));
  sub->add_option("--architecture", opts->architecture,
                  "architecture config (e.g. configs/models/deberta-v3-quickstart.json) written "
                  "to --out/config.json with vocab_size set to the tokenizer's size");
  sub->add_option("--exclude-task-types", opts->excluded_task_types,
                  "comma-separated task types refused in pair files (held-out, unseen task "
                  "types); default the paper's three")
      ->delimiter(',')
      ->capture_default_str();
  add_force_flag(sub, &opts->force);
  sub->callback([opts] {
    train::VocabResult r = train::build_vocabulary(*opts);
    fmt::print("vocabulary: {} pieces ({} ids with [MASK]) from {} texts in {}\n", r.pieces, r.size,
               r.sentences, opts->out.string());
  });
}

}  // namespace cohex::cli
