#include "model/tokenizer.h"

#include "core/error.h"
#include "core/json_fields.h"
#include "model/tokenizer_bert.h"
#include "model/tokenizer_deberta_v2.h"
#include "model/tokenizer_roberta.h"

namespace cohex::model {
namespace fs = std::filesystem;

void truncate_longest_first(std::vector<int>* a, std::vector<int>* b, int budget) {
  // transformers 4.27 truncate_sequences, LONGEST_FIRST with truncation_side "right": one token
  // at a time from the end of the longer sequence; on a tie from the second.
  long long remove = static_cast<long long>(a->size() + b->size()) - budget;
  for (long long k = 0; k < remove; ++k) {
    if (a->size() > b->size()) {
      a->pop_back();
    } else if (!b->empty()) {
      b->pop_back();
    }
  }
}

std::unique_ptr<Tokenizer> load_tokenizer(const fs::path& dir) {
  fs::path config_path = dir / "config.json";
  if (!fs::exists(config_path)) throw UserError(config_path.string() + ": file not found");
  Json config = read_json_file(config_path.string());
  auto it = config.find("model_type");
  if (it == config.end() || !it->is_string()) {
    throw UserError(config_path.string() + ": missing or non-string \"model_type\"");
  }
  const std::string type = it->get<std::string>();
  if (type == "deberta-v2") return std::make_unique<DebertaV2Tokenizer>(dir);
  if (type == "bert") return std::make_unique<BertTokenizer>(dir);
  if (type == "roberta") return std::make_unique<RobertaTokenizer>(dir);
  throw UserError(config_path.string() + ": model_type \"" + type +
                  "\" has no tokenizer (expected deberta-v2, bert or roberta)");
}

}  // namespace cohex::model
