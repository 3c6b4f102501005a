#include "data/dataset.h"

#include <functional>
#include <unordered_map>

#include "core/error.h"
#include "core/file_kind.h"
#include "core/file_util.h"
#include "core/json_fields.h"
#include "core/json_record.h"
#include "core/labels.h"

namespace cohex::data {

const std::vector<std::string> kTripletKeys = {
    "task_id", "plan_until_failure", "action",    "observation", "explanation",
    "label",   "L_plan_exp",         "L_obs_exp", "comment",     "SRL"};

namespace {

// Error prefix for record `index`, naming the task_id once it is known.
std::string record_where(const std::string& source, size_t index, const std::string* task_id) {
  std::string where = source + ": record " + std::to_string(index);
  if (task_id) where += " (task_id " + *task_id + ")";
  return where;
}

// `base` ("SOURCE: line N") naming the task_id once it is known.
std::string with_task_id(const std::string& base, const std::string* task_id) {
  return task_id ? base + " (task_id " + *task_id + ")" : base;
}

[[noreturn]] void field_error(const std::string& where,
                              const std::string& field,
                              const std::string& problem) {
  throw UserError(where + ": field \"" + field + "\" " + problem);
}

// Reads a required, non-empty list of strings.
std::vector<std::string> get_string_list(const Json& record,
                                         const std::string& key,
                                         const std::string& where) {
  auto it = record.find(key);
  if (it == record.end()) field_error(where, key, "is missing");
  if (!it->is_array()) {
    field_error(where, key, std::string("must be a list of strings, got ") + it->type_name());
  }
  std::vector<std::string> out;
  out.reserve(it->size());
  for (size_t i = 0; i < it->size(); ++i) {
    const Json& item = (*it)[i];
    if (!item.is_string()) {
      field_error(where, key,
                  "item " + std::to_string(i) + " must be a string, got " + item.type_name());
    }
    out.push_back(item.get<std::string>());
  }
  return out;
}

void check_label(const std::string& value, const std::string& key, const std::string& where) {
  if (!parse_coherence(value))
    field_error(where, key, "must be one of E, N, C, got \"" + value + "\"");
}

void check_non_empty(const std::vector<std::string>& list,
                     const std::string& key,
                     const std::string& where) {
  if (list.empty()) field_error(where, key, "must not be an empty list");
}

bool is_standard_key(const std::string& key) {
  for (const auto& k : kTripletKeys) {
    if (k == key) return true;
  }
  return false;
}

// Parses one record; `base` names it ("SOURCE: record 3" or "SOURCE: line 4").
Triplet parse_record(const Json& record, const std::string& base) {
  if (!record.is_object()) {
    throw UserError(base + ": expected a JSON object, got " + record.type_name());
  }
  Triplet t;
  t.task_id = record::string_field(record, "task_id", base);
  const std::string where = with_task_id(base, &t.task_id);
  t.plan_until_failure = get_string_list(record, "plan_until_failure", where);
  t.action = record::string_field(record, "action", where);
  t.observation = get_string_list(record, "observation", where);
  t.explanation = record::string_field(record, "explanation", where);
  t.label = record::string_field(record, "label", where);
  t.l_plan_exp = record::string_field(record, "L_plan_exp", where);
  t.l_obs_exp = record::string_field(record, "L_obs_exp", where);
  if (record.contains("comment")) t.comment = record::string_field(record, "comment", where);
  if (auto it = record.find("SRL"); it != record.end()) t.srl = *it;
  for (auto it = record.begin(); it != record.end(); ++it) {
    if (!is_standard_key(it.key())) t.extra[it.key()] = it.value();
  }
  validate_triplet(t, where);
  return t;
}

}  // namespace

void validate_triplet(const Triplet& t, const std::string& where) {
  if (t.task_id.empty() || t.task_id.front() == '-') {
    field_error(where, "task_id",
                "must start with a task type, e.g. \"boilWater-1\", got \"" + t.task_id + "\"");
  }
  check_non_empty(t.plan_until_failure, "plan_until_failure", where);
  check_non_empty(t.observation, "observation", where);
  check_label(t.label, "label", where);
  check_label(t.l_plan_exp, "L_plan_exp", where);
  check_label(t.l_obs_exp, "L_obs_exp", where);
  // SRL holds one object per predicate: [{"failed": [["ARG1", "The robot plan"], ...]}, ...].
  if (t.srl && !t.srl->is_array()) {
    field_error(where, "SRL", std::string("must be a list, got ") + t.srl->type_name());
  }
  if (!t.extra.is_object()) {
    throw UserError(where + ": extra fields must be a JSON object, got " + t.extra.type_name());
  }
  for (auto it = t.extra.begin(); it != t.extra.end(); ++it) {
    if (is_standard_key(it.key())) {
      throw UserError(where + ": extra field \"" + it.key() + "\" shadows a standard field");
    }
  }
}

std::vector<Triplet> parse_triplets_json(const std::string& text, const std::string& source) {
  Json doc = parse_json(text, source);
  if (!doc.is_array()) {
    throw UserError(source + ": expected a JSON array of records, got " + doc.type_name());
  }
  std::vector<Triplet> out;
  out.reserve(doc.size());
  std::unordered_map<std::string, size_t> first_index;
  for (size_t i = 0; i < doc.size(); ++i) {
    Triplet t = parse_record(doc[i], source + ": record " + std::to_string(i));
    auto [it, inserted] = first_index.emplace(t.task_id, i);
    if (!inserted) {
      field_error(record_where(source, i, &t.task_id), "task_id",
                  "duplicates record " + std::to_string(it->second));
    }
    out.push_back(std::move(t));
  }
  return out;
}

std::vector<Triplet> read_triplets_json(const std::string& path) {
  return parse_triplets_json(read_file(path), path);
}

std::vector<Triplet> parse_triplets_jsonl(const std::string& text, const std::string& source) {
  std::vector<Triplet> out;
  std::unordered_map<std::string, std::string> first_line;
  for_each_json_line(text, source, [&](const Json& record, const std::string& where) {
    Triplet t = parse_record(record, where);
    auto [it, inserted] = first_line.emplace(t.task_id, where.substr(source.size() + 2));
    if (!inserted)
      field_error(with_task_id(where, &t.task_id), "task_id", "duplicates " + it->second);
    out.push_back(std::move(t));
  });
  return out;
}

std::vector<Triplet> parse_triplets_any(const std::string& text,
                                        const std::string& source,
                                        const std::string& role) {
  const FileKind kind = sniff_file_kind(text);
  const char first = first_content_char(text);
  // Triplets, or JSON that only the triplet parsers can say more about (a malformed record, a
  // record without plan_until_failure), whose messages name the record and the field.
  if (kind == FileKind::kTripletsArray || (first == '[' && kind == FileKind::kJsonMalformed) ||
      kind == FileKind::kJsonOther) {
    return parse_triplets_json(text, source);
  }
  if (kind == FileKind::kTripletsLines || kind == FileKind::kJsonLinesOther ||
      (first == '{' && kind == FileKind::kJsonMalformed)) {
    return parse_triplets_jsonl(text, source);
  }
  throw UserError(wrong_kind_message(source, kind, role, kExpectedTriplets));
}

std::vector<Triplet> read_triplets_any(const std::string& path, const std::string& role) {
  check_exists(path, role);
  return parse_triplets_any(read_file(path), path, role);
}

namespace {

// One record as the authors' files order its keys.
OrderedJson ordered_record(const Triplet& t) {
  OrderedJson r;
  r["task_id"] = t.task_id;
  r["plan_until_failure"] = t.plan_until_failure;
  r["action"] = t.action;
  r["observation"] = t.observation;
  r["explanation"] = t.explanation;
  r["label"] = t.label;
  r["L_plan_exp"] = t.l_plan_exp;
  r["L_obs_exp"] = t.l_obs_exp;
  if (t.comment) r["comment"] = *t.comment;
  // SRL frames hold one key each, so the sorted keys of Json keep the authors' order.
  if (t.srl) r["SRL"] = OrderedJson::parse(t.srl->dump());
  for (auto it = t.extra.begin(); it != t.extra.end(); ++it) {
    r[it.key()] = OrderedJson::parse(it.value().dump());
  }
  return r;
}

std::string dump_ascii(const OrderedJson& doc, int indent) {
  try {
    // Python's json.dump(indent=1) with its default ensure_ascii=True.
    return doc.dump(indent, /*indent_char=*/' ', /*ensure_ascii=*/true);
  } catch (const nlohmann::json::type_error& e) {
    throw UserError(std::string("cannot serialise dataset (invalid UTF-8 in a string?): ") +
                    e.what());
  }
}

}  // namespace

std::string format_triplets_json(const std::vector<Triplet>& triplets) {
  OrderedJson doc = OrderedJson::array();
  for (const auto& t : triplets) doc.push_back(ordered_record(t));
  return dump_ascii(doc, 1);
}

std::string format_triplet_element(const Triplet& triplet) {
  OrderedJson doc = OrderedJson::array();
  doc.push_back(ordered_record(triplet));
  std::string text = dump_ascii(doc, 1);  // "[\n {...}\n]"
  return text.substr(2, text.size() - 4);
}

std::string format_triplet_line(const Triplet& triplet) {
  return dump_ascii(ordered_record(triplet), -1);
}

namespace {

// Validates every triplet and writes `format(triplets)` atomically to `path`.
void write_checked(const std::string& path,
                   const std::vector<Triplet>& triplets,
                   const std::function<std::string(const std::vector<Triplet>&)>& format) {
  std::unordered_map<std::string, size_t> first_index;
  for (size_t i = 0; i < triplets.size(); ++i) {
    const std::string where = record_where(path, i, &triplets[i].task_id);
    validate_triplet(triplets[i], where);
    auto [it, inserted] = first_index.emplace(triplets[i].task_id, i);
    if (!inserted) field_error(where, "task_id", "duplicates record " + std::to_string(it->second));
  }
  std::string text;
  try {
    text = format(triplets);
  } catch (const UserError& e) {
    throw UserError(path + ": " + e.what());
  }
  write_file_atomic(path, text);
}

}  // namespace

void write_triplets_json(const std::string& path, const std::vector<Triplet>& triplets) {
  write_checked(path, triplets, format_triplets_json);
}

void write_triplets_jsonl(const std::string& path, const std::vector<Triplet>& triplets) {
  write_checked(path, triplets, [](const std::vector<Triplet>& all) {
    std::string text;
    for (const Triplet& t : all) text += format_triplet_line(t) + "\n";
    return text;
  });
}

}  // namespace cohex::data
