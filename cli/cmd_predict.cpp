// `cohex predict`: a Hugging Face model folder's logits, probabilities and labels for each pair.

#include <cstdio>
#include <memory>

#include "cli/commands.h"
#include "core/error.h"
#include "core/file_kind.h"
#include "core/file_util.h"
#include "data/pairs.h"
#include "model/auto.h"
#include "model/pair_io.h"
#include "model/predict.h"
#include "model/quantize.h"

namespace cohex::cli {

namespace {

struct PredictFlags {
  std::string model_dir;
  std::string input;
  std::string output;
  model::PredictOptions options;
  model::Quantize quantize = model::Quantize::kNone;
};

}  // namespace

std::vector<model::TextPair> read_pair_input(const std::string& path) {
  // Read once: the input may be a pipe (--data /dev/stdin), which a second read finds empty.
  check_exists(path, "--data");
  const std::string text = read_file(path);
  return is_triplets_kind(sniff_file_kind(text))
             ? model::pair_rows_of(data::parse_pairs_any(text, path, "--data"))
             : model::parse_pair_rows(text, path, "--data");
}

CLI::Option* add_quantize_option(CLI::App* sub, model::Quantize* quantize) {
  return sub
      ->add_option_function<std::string>(
          "--quantize",
          [quantize](const std::string& text) {
            if (text == "none" || text == "int8") {
              *quantize = text == "int8" ? model::Quantize::kInt8 : model::Quantize::kNone;
              return;
            }
            throw CLI::ValidationError("--quantize", "expected none or int8, got '" + text + "'");
          },
          "none, or int8: the Linear layers run int8 dynamic-quantized (int8 weights per output "
          "channel, activations quantized per batch at run time; LibTorch's onednn engine, else "
          "fbgemm or qnnpack); for inference, the model's files are not changed")
      ->option_text("MODE")
      ->default_str("none");
}

void add_predict_command(CLI::App& app) {
  auto flags = std::make_shared<PredictFlags>();
  auto* sub = app.add_subcommand(
      "predict",
      "Classify premise/hypothesis pairs with a Hugging Face model folder (DeBERTa-v2/v3, BERT, "
      "RoBERTa): one JSON line per pair, in input order, in the predictions format `cohex eval "
      "--predictions` reads: {\"task_id\", \"premise_type\" (split TSV input), \"label\" (C/E/N "
      "when the model's labels map to them), \"probs\" keyed by label, \"logits\" in the model's "
      "own label order, \"model_label\"}");
  sub->add_option("--model", flags->model_dir,
                  "Hugging Face model folder (config.json, model.safetensors or "
                  "pytorch_model.bin, tokenizer files)")
      ->required();
  auto* data = sub->add_option("--data", flags->input,
                               "pairs, by content: JSONL with \"premise\" and \"hypothesis\" per "
                               "line, a premise/hypothesis TSV, a split TSV written by `cohex "
                               "split`, or a datagen triplets file (its pairs)");
  auto* out =
      sub->add_option("--out", flags->output, "JSONL file to write (atomically); default stdout");
  // --input and --output: the older spellings, kept so that existing scripts still run; every
  // command now names its input --data and its output --out (as eval and rules do).
  add_deprecated_alias(sub, data, "--input", &flags->input);
  add_deprecated_alias(sub, out, "--output", &flags->output);
  sub->add_option("--batch-size", flags->options.batch_size, "pairs per forward pass")
      ->capture_default_str()
      ->check(positive_number());
  sub->add_option("--max-length", flags->options.max_length,
                  "truncate each pair (longest_first) to this many tokens, special tokens "
                  "included; 0 = no truncation")
      ->capture_default_str()
      ->check(non_negative_number());
  add_quantize_option(sub, &flags->quantize);
  sub->callback([flags] {
    if (flags->input.empty()) throw UserError("cohex predict: --data is required");
    const std::vector<model::TextPair> rows = read_pair_input(flags->input);
    std::vector<std::pair<std::string, std::string>> pairs;
    for (const auto& r : rows) pairs.emplace_back(r.premise, r.hypothesis);
    model::LoadOptions load;
    load.quantize = flags->quantize;
    auto loaded = model::load_pretrained(flags->model_dir, load);
    auto predictions = model::predict(*loaded.model, *loaded.tokenizer, pairs, flags->options);
    std::string out =
        model::predictions_jsonl(predictions, model::prediction_keys(loaded.model->config()), rows);
    if (flags->output.empty()) {
      std::fwrite(out.data(), 1, out.size(), stdout);
      std::fflush(stdout);
    } else {
      write_file_atomic(flags->output, out);
    }
  });
}

}  // namespace cohex::cli
