// `cohex tokenize`: the token ids a model folder's tokenizer gives each pair (as Hugging Face's
// slow tokenizer would), one JSONL line per pair on stdout.

#include <cstdio>
#include <memory>

#include "cli/commands.h"
#include "core/error.h"
#include "model/pair_io.h"
#include "model/tokenizer.h"

namespace cohex::cli {

namespace {

struct TokenizeFlags {
  std::string model_dir;
  std::string input;
  int max_length = 512;
};

}  // namespace

void add_tokenize_command(CLI::App& app) {
  auto flags = std::make_shared<TokenizeFlags>();
  auto* sub = app.add_subcommand(
      "tokenize",
      "Tokenise premise/hypothesis pairs with a Hugging Face model folder's tokenizer: prints "
      "one JSON line {\"tokens\", \"input_ids\", \"token_type_ids\"} per pair");
  sub->add_option("--model", flags->model_dir,
                  "Hugging Face model folder (config.json and the tokenizer files)")
      ->required();
  auto* data = sub->add_option("--data", flags->input,
                               "pairs, by content: JSONL with \"premise\" and \"hypothesis\" per "
                               "line, a premise/hypothesis TSV, a split TSV written by `cohex "
                               "split`, or a datagen triplets file (its pairs)");
  // --input: the older spelling, kept so that existing scripts still run; every command now
  // names its input --data (as eval, rules and predict do).
  add_deprecated_alias(sub, data, "--input", &flags->input);
  sub->add_option("--max-length", flags->max_length,
                  "truncate each pair (longest_first) to this many tokens, special tokens "
                  "included; 0 = no truncation")
      ->capture_default_str()
      ->check(non_negative_number());
  sub->callback([flags] {
    if (flags->input.empty()) throw UserError("cohex tokenize: --data is required");
    auto tokenizer = model::load_tokenizer(flags->model_dir);
    std::vector<std::pair<std::string, std::string>> pairs;
    for (model::TextPair& r : read_pair_input(flags->input)) {
      pairs.emplace_back(std::move(r.premise), std::move(r.hypothesis));
    }
    std::string out = model::tokenize_pairs_jsonl(*tokenizer, pairs, flags->max_length);
    std::fwrite(out.data(), 1, out.size(), stdout);
    std::fflush(stdout);
  });
}

}  // namespace cohex::cli
