// Fuzz target: a model folder's config.json, for each architecture, through what load_pretrained
// does with it: read_json_file, then the architecture's config parser (dispatched on model_type
// as create_classifier does), then, for configs small enough to build in a millisecond,
// create_classifier itself and one forward pass of a short batch.
// Invariant: a UserError naming the file, or a model whose logits are [1, num_labels].

#include <algorithm>

#include "core/json_fields.h"
#include "fuzz/fuzz_util.h"
#include "model/auto.h"
#include "model/bert.h"
#include "model/deberta_v2.h"

namespace {

// A bound on the parameters of the model a config describes, to build only small ones (a config
// of 24 layers of width 1536 is valid, and takes a second and 2 GB to build).
bool small(int64_t vocab, int64_t hidden, int64_t layers, int64_t inter, int64_t positions) {
  const int64_t kMax = 1 << 16;
  for (int64_t v : {vocab, hidden, layers, inter, positions}) {
    if (v > kMax) return false;
  }
  return (vocab + positions) * hidden + layers * (4 * hidden * hidden + 2 * hidden * inter) <
         (1 << 18);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace cohex;
  const auto path = fuzz::write_input("config.json", data, size).string();
  fuzz::accepted(path, [&] {
    const Json config = read_json_file(path);
    if (!config.is_object() || !config.contains("model_type") ||
        !config["model_type"].is_string()) {
      model::create_classifier(config, path);  // the refusal
      fuzz::check(false, "create_classifier accepted a config without a model_type string");
    }
    const std::string type = config["model_type"].get<std::string>();
    bool build = false;
    int64_t labels = 0;
    if (type == "deberta-v2") {
      const model::DebertaV2Config c = model::parse_deberta_v2_config(config, path);
      build = small(c.vocab_size, std::max(c.hidden_size, c.embedding_size), c.num_hidden_layers,
                    c.intermediate_size, c.max_position_embeddings + 2 * c.attention_span()) &&
              c.num_attention_heads * c.head_size() <= (1 << 12) && c.conv_kernel_size < 64;
      labels = c.num_labels();
    } else if (type == "bert" || type == "roberta") {
      const model::BertConfig c = model::parse_bert_config(config, path, type == "roberta");
      build = small(c.vocab_size, c.hidden_size, c.num_hidden_layers, c.intermediate_size,
                    c.max_position_embeddings + c.type_vocab_size);
      labels = static_cast<int64_t>(c.common.id2label.size());
    }
    if (type != "deberta-v2" && type != "bert" && type != "roberta") build = true;  // refused
    if (!build || labels > 1024) return;
    model::SequenceClassifier m = model::create_classifier(config, path);
    m->eval();
    torch::NoGradGuard no_grad;
    model::Batch batch;
    const int64_t limit = m->max_input_length();  // 0: unlimited
    const int64_t length = limit == 0 ? 4 : std::min<int64_t>(4, limit);
    if (length < 1) return;  // a model that embeds no input; loading it is all there is
    batch.input_ids = torch::zeros({1, length}, torch::kInt64);
    batch.attention_mask = torch::ones({1, length}, torch::kInt64);
    if (m->uses_token_type_ids()) batch.token_type_ids = torch::zeros({1, length}, torch::kInt64);
    const torch::Tensor logits = m->forward(batch);
    fuzz::check(logits.dim() == 2 && logits.size(0) == 1 && logits.size(1) == labels,
                "logits of shape " + std::to_string(logits.dim()) + "-d");
  });
  return 0;
}
