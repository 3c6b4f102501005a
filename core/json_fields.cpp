#include "core/json_fields.h"

#include <vector>

#include "core/file_util.h"
#include "core/suggest.h"

namespace cohex {

JsonFields::JsonFields(const Json& object, std::string where)
    : object_(object), where_(std::move(where)) {
  if (!object_.is_object()) {
    throw UserError(where_ + ": expected a JSON object, got " + object_.type_name());
  }
}

const Json& JsonFields::object(const std::string& key) {
  static const Json kEmpty = Json::object();
  known_.insert(key);
  auto it = object_.find(key);
  if (it == object_.end() || it->is_null()) return kEmpty;
  if (!it->is_object()) {
    throw KeyError(where_, key, "key \"" + key + "\"",
                   std::string(" must be an object, got ") + it->type_name());
  }
  return *it;
}

void JsonFields::finish() const {
  for (auto it = object_.begin(); it != object_.end(); ++it) {
    if (known_.count(it.key())) continue;
    const std::vector<std::string> valid(known_.begin(), known_.end());
    std::string list;
    for (const auto& k : valid) list += (list.empty() ? "" : ", ") + k;
    throw KeyError(where_, it.key(), "unknown key \"" + it.key() + "\"",
                   did_you_mean(it.key(), valid, '"') + " (valid keys: " + list + ")");
  }
}

Json parse_json(const std::string& text, const std::string& source) {
  try {
    // A UTF-8 byte-order mark is not JSON but editors write one; it carries no meaning.
    if (text.compare(0, 3, "\xEF\xBB\xBF") == 0) return Json::parse(text.begin() + 3, text.end());
    return Json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    throw UserError(source + ": malformed JSON at byte " + std::to_string(e.byte) + ": " +
                    e.what());
  } catch (const nlohmann::json::out_of_range& e) {
    // A number no double holds (1e309): nlohmann's out_of_range, not a parse_error (found by
    // every JSON fuzz target).
    throw UserError(source + ": a number in the JSON is out of range: " + e.what());
  }
}

void for_each_json_line(
    const std::string& text,
    const std::string& source,
    const std::function<void(const Json& record, const std::string& where)>& fn) {
  size_t pos = text.compare(0, 3, "\xEF\xBB\xBF") == 0 ? 3 : 0;
  size_t line_no = 0;
  while (pos < text.size()) {
    const size_t nl = text.find('\n', pos);
    const size_t end = nl == std::string::npos ? text.size() : nl;
    const std::string line = text.substr(pos, end - pos);
    pos = end + 1;
    ++line_no;
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    const std::string where = source + ": line " + std::to_string(line_no);
    const Json record = parse_json(line, where);
    if (!record.is_object()) throw UserError(where + ": expected a JSON object");
    fn(record, where);
  }
}

Json read_json_file(const std::string& path) { return parse_json(read_file(path), path); }

namespace {

// The dotted key of a `--set key.sub=value` assignment, split at the dots ("" when malformed).
std::vector<std::string> override_path(const std::string& assignment) {
  std::vector<std::string> parts;
  const size_t eq = assignment.find('=');
  if (eq == std::string::npos) return parts;
  const std::string key = assignment.substr(0, eq);
  size_t start = 0;
  while (true) {
    const size_t dot = key.find('.', start);
    parts.push_back(key.substr(start, dot == std::string::npos ? std::string::npos : dot - start));
    if (dot == std::string::npos) return parts;
    start = dot + 1;
  }
}

}  // namespace

void throw_if_from_override(const KeyError& e,
                            const std::vector<std::string>& overrides,
                            const std::string& source) {
  for (const std::string& o : overrides) {
    const std::vector<std::string> path = override_path(o);
    // The override names e's key at depth d when e's place is SOURCE: path[0]: ... path[d-1].
    std::string where = source;
    std::string section;
    for (const std::string& part : path) {
      if (e.where() == where && e.key() == part) {
        throw UserError("--set " + o + ": " + e.problem(section.empty() ? "" : " in " + section));
      }
      where += ": " + part;
      section += (section.empty() ? "" : ".") + part;
    }
  }
}

void apply_override(Json* doc, const std::string& assignment) {
  auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0) {
    throw UserError("--set " + assignment + ": expected key=value (e.g. train.epochs=1)");
  }
  std::string key = assignment.substr(0, eq);
  std::string value = assignment.substr(eq + 1);
  Json parsed;
  try {
    parsed = Json::parse(value);
  } catch (const nlohmann::json::parse_error&) {
    parsed = value;
  } catch (const nlohmann::json::out_of_range&) {
    throw UserError("--set " + assignment + ": the number is out of range");
  }
  Json* node = doc;
  size_t start = 0;
  while (true) {
    size_t dot = key.find('.', start);
    std::string part =
        key.substr(start, dot == std::string::npos ? std::string::npos : dot - start);
    if (part.empty()) throw UserError("--set " + assignment + ": empty key component");
    if (!node->is_object())
      throw UserError("--set " + assignment + ": \"" + part + "\" is not inside an object");
    if (dot == std::string::npos) {
      (*node)[part] = parsed;
      return;
    }
    node = &(*node)[part];
    if (node->is_null()) *node = Json::object();
    start = dot + 1;
  }
}

}  // namespace cohex
