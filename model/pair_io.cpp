#include "model/pair_io.h"

#include "core/error.h"
#include "core/file_util.h"
#include "core/json_fields.h"
#include "core/pair_record.h"

namespace cohex::model {

std::vector<std::pair<std::string, std::string>> read_text_pairs(
    const std::filesystem::path& path) {
  const std::string text = read_file(path);
  const std::string source = path.string();
  std::vector<std::pair<std::string, std::string>> pairs;
  size_t first = text.find_first_not_of(" \t\r\n");
  if (first != std::string::npos && text[first] == '{') {
    size_t pos = 0, line_no = 0;
    while (pos < text.size()) {
      size_t nl = text.find('\n', pos);
      size_t end = nl == std::string::npos ? text.size() : nl;
      std::string line = text.substr(pos, end - pos);
      pos = end + 1;
      ++line_no;
      if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
      const std::string where = source + ": line " + std::to_string(line_no);
      Json record = parse_json(line, where);
      if (!record.is_object()) throw UserError(where + ": expected a JSON object");
      std::string fields[2];
      const char* names[2] = {"premise", "hypothesis"};
      for (int k = 0; k < 2; ++k) {
        auto it = record.find(names[k]);
        if (it == record.end() || !it->is_string()) {
          throw UserError(where + ": field \"" + names[k] + "\" missing or not a string");
        }
        fields[k] = it->get<std::string>();
      }
      pairs.emplace_back(std::move(fields[0]), std::move(fields[1]));
    }
    return pairs;
  }
  for (auto& r : parse_pairs_tsv(text, source)) {
    pairs.emplace_back(std::move(r.premise), std::move(r.hypothesis));
  }
  return pairs;
}

std::string encoding_jsonl(const Encoding& e) {
  OrderedJson j;
  j["tokens"] = e.tokens;
  j["input_ids"] = e.input_ids;
  j["token_type_ids"] = e.token_type_ids;
  return j.dump(-1, ' ', false, OrderedJson::error_handler_t::replace) + "\n";
}

std::string prediction_jsonl(const Prediction& p) {
  OrderedJson j;
  j["logits"] = p.logits;
  j["probs"] = p.probs;
  j["label"] = p.label;
  j["coherence"] = p.coherence ? OrderedJson(to_string(*p.coherence)) : OrderedJson(nullptr);
  return j.dump(-1, ' ', false, OrderedJson::error_handler_t::replace) + "\n";
}

std::string tokenize_pairs_jsonl(const Tokenizer& tokenizer,
                                 const std::vector<std::pair<std::string, std::string>>& pairs,
                                 int max_length) {
  if (max_length < 0) throw UserError("max length must be 0 (none) or positive");
  std::string out;
  for (const auto& [premise, hypothesis] : pairs) {
    out += encoding_jsonl(tokenizer.encode_pair(premise, hypothesis, max_length));
  }
  return out;
}

std::string predictions_jsonl(const std::vector<Prediction>& predictions) {
  std::string out;
  for (const auto& p : predictions) out += prediction_jsonl(p);
  return out;
}

}  // namespace cohex::model
