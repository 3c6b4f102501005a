#include "core/pair_record.h"

#include <map>
#include <string_view>

#include "core/error.h"
#include "core/file_util.h"
#include "core/json_fields.h"
#include "core/labels.h"

namespace cohex {

const std::vector<std::string> kPairColumns = {"task_id", "task_type",  "premise_type",
                                               "premise", "hypothesis", "label"};

std::string quote_tsv_field(const std::string& field) {
  if (field.find_first_of("\t\"\r\n") == std::string::npos) return field;
  std::string out = "\"";
  for (char c : field) {
    if (c == '"') out += '"';
    out += c;
  }
  out += '"';
  return out;
}

std::string format_pairs_tsv(const std::vector<PairRecord>& pairs) {
  std::string out;
  for (size_t i = 0; i < kPairColumns.size(); ++i) out += (i ? "\t" : "") + kPairColumns[i];
  out += '\n';
  for (const auto& p : pairs) {
    const std::string* fields[] = {&p.task_id, &p.task_type,  &p.premise_type,
                                   &p.premise, &p.hypothesis, &p.label};
    for (size_t i = 0; i < 6; ++i) {
      if (i) out += '\t';
      out += quote_tsv_field(*fields[i]);
    }
    out += '\n';
  }
  return out;
}

namespace {

// The offset of the first byte that is not well-formed UTF-8 (RFC 3629: no overlong forms, no
// surrogates, nothing above U+10FFFF), or npos. JSON Lines are checked by the JSON parser; the
// TSV reader checks the same, so that one file is refused alike in either format.
size_t invalid_utf8_at(const std::string& s) {
  const auto* b = reinterpret_cast<const unsigned char*>(s.data());
  const size_t n = s.size();
  for (size_t i = 0; i < n;) {
    const unsigned char c = b[i];
    size_t len = 0;
    unsigned char lo = 0x80, hi = 0xBF;  // the allowed range of the second byte
    if (c < 0x80) {
      ++i;
      continue;
    } else if (c >= 0xC2 && c <= 0xDF) {
      len = 2;
    } else if (c >= 0xE0 && c <= 0xEF) {
      len = 3;
      if (c == 0xE0) lo = 0xA0;  // overlong
      if (c == 0xED) hi = 0x9F;  // surrogates
    } else if (c >= 0xF0 && c <= 0xF4) {
      len = 4;
      if (c == 0xF0) lo = 0x90;  // overlong
      if (c == 0xF4) hi = 0x8F;  // above U+10FFFF
    } else {
      return i;
    }
    if (i + len > n || b[i + 1] < lo || b[i + 1] > hi) return i;
    for (size_t k = 2; k < len; ++k) {
      if (b[i + k] < 0x80 || b[i + k] > 0xBF) return i;
    }
    i += len;
  }
  return std::string::npos;
}

// A UTF-8 byte-order mark (spreadsheet exports write one) is not part of the first column.
std::string without_bom(const std::string& text) {
  const std::string_view bom = "\xEF\xBB\xBF";
  return text.compare(0, bom.size(), bom) == 0 ? text.substr(bom.size()) : text;
}

// Splits CSV-style records with '\t' separators and '"' quoting. Returns rows of fields and
// the 1-based line number where each row starts.
std::vector<std::pair<size_t, std::vector<std::string>>> split_rows(const std::string& text,
                                                                    const std::string& source) {
  std::vector<std::pair<size_t, std::vector<std::string>>> rows;
  size_t i = 0, line = 1;
  const size_t n = text.size();
  while (i < n) {
    size_t row_line = line;
    std::vector<std::string> fields;
    std::string field;
    bool row_done = false;
    while (!row_done) {
      if (i < n && text[i] == '"') {
        ++i;
        while (true) {
          if (i >= n) {
            throw UserError(source + ": line " + std::to_string(row_line) +
                            ": unterminated quoted field");
          }
          char c = text[i++];
          if (c == '"') {
            if (i < n && text[i] == '"') {
              field += '"';
              ++i;
            } else {
              break;
            }
          } else {
            if (c == '\n') ++line;
            field += c;
          }
        }
      }
      while (i < n && text[i] != '\t' && text[i] != '\n' && text[i] != '\r') field += text[i++];
      fields.push_back(std::move(field));
      field.clear();
      if (i >= n) {
        row_done = true;
      } else if (text[i] == '\t') {
        ++i;
      } else {
        if (text[i] == '\r') ++i;
        if (i < n && text[i] == '\n') ++i;
        ++line;
        row_done = true;
      }
    }
    if (fields.size() == 1 && fields[0].empty()) continue;  // blank line
    rows.emplace_back(row_line, std::move(fields));
  }
  return rows;
}

}  // namespace

std::vector<PairRecord> parse_pairs_tsv(const std::string& given, const std::string& source) {
  const std::string text = without_bom(given);
  const size_t first = text.find_first_not_of(" \t\r\n");
  if (first != std::string::npos && (text[first] == '{' || text[first] == '[')) {
    throw UserError(source +
                    ": expected a split TSV (a tab-separated header task_id, task_type, "
                    "premise_type, premise, hypothesis, label), found JSON");
  }
  auto rows = split_rows(text, source);
  if (rows.empty()) throw UserError(source + ": empty file (expected a header line)");
  const auto& header = rows[0].second;
  if (header == std::vector<std::string>{"premise", "hypothesis"}) {
    throw UserError(source +
                    ": a two-column premise/hypothesis file holds no labels (it is input for "
                    "predict and tokenize); labelled pairs need the six columns task_id, "
                    "task_type, premise_type, premise, hypothesis, label, or JSON Lines with "
                    "\"premise\", \"hypothesis\" and \"label\"");
  }
  if (header.size() == 1 && header[0].find(',') != std::string::npos) {
    throw UserError(source +
                    ": expected tab-separated columns, found commas in the header (a "
                    "comma-separated file? cohex's split files separate columns by tabs)");
  }
  std::map<std::string, size_t> col;
  for (size_t i = 0; i < header.size(); ++i) col[header[i]] = i;
  for (const auto& name : kPairColumns) {
    if (!col.count(name)) {
      throw UserError(source + ": header lacks column \"" + name +
                      "\" (expected task_id, task_type, premise_type, premise, hypothesis, "
                      "label)");
    }
  }
  if (header.size() != kPairColumns.size()) {
    throw UserError(source + ": header has " + std::to_string(header.size()) +
                    " columns, expected 6");
  }
  std::vector<PairRecord> out;
  out.reserve(rows.size() - 1);
  for (size_t r = 1; r < rows.size(); ++r) {
    const auto& [line, f] = rows[r];
    std::string where = source + ": line " + std::to_string(line);
    if (f.size() != header.size()) {
      throw UserError(where + ": expected 6 tab-separated fields, got " + std::to_string(f.size()));
    }
    for (size_t k = 0; k < f.size(); ++k) {
      if (const size_t at = invalid_utf8_at(f[k]); at != std::string::npos) {
        throw UserError(where + ": field \"" + header[k] + "\" is not valid UTF-8 (byte " +
                        std::to_string(at + 1) + " of the field)");
      }
    }
    PairRecord p;
    p.task_id = f[col["task_id"]];
    p.task_type = f[col["task_type"]];
    p.premise_type = f[col["premise_type"]];
    p.premise = f[col["premise"]];
    p.hypothesis = f[col["hypothesis"]];
    p.label = f[col["label"]];
    if (!parse_coherence(p.label)) {
      throw UserError(where + ": field \"label\" must be one of E, N, C, got \"" + p.label + "\"");
    }
    if (p.premise_type != "plan" && p.premise_type != "observation") {
      throw UserError(where + ": field \"premise_type\" must be plan or observation, got \"" +
                      p.premise_type + "\"");
    }
    out.push_back(std::move(p));
  }
  return out;
}

std::vector<PairRecord> read_pairs_tsv(const std::string& path) {
  return parse_pairs_tsv(read_file(path), path);
}

std::vector<PairRecord> parse_pairs_jsonl(const std::string& text, const std::string& source) {
  std::vector<PairRecord> out;
  for_each_json_line(text, source, [&](const Json& record, const std::string& where) {
    PairRecord p;
    auto field = [&](const char* name, std::string* to, bool required) {
      auto it = record.find(name);
      if (it == record.end()) {
        if (required) throw UserError(where + ": field \"" + name + "\" missing");
        return;
      }
      if (!it->is_string()) {
        throw UserError(where + ": field \"" + name + "\" must be a string, got " +
                        it->type_name());
      }
      *to = it->get<std::string>();
    };
    field("premise", &p.premise, true);
    field("hypothesis", &p.hypothesis, true);
    field("label", &p.label, true);
    field("task_id", &p.task_id, false);
    field("task_type", &p.task_type, false);
    field("premise_type", &p.premise_type, false);
    if (!parse_coherence(p.label)) {
      throw UserError(where + ": field \"label\" must be one of E, N, C, got \"" + p.label + "\"");
    }
    if (!p.premise_type.empty() && p.premise_type != "plan" && p.premise_type != "observation") {
      throw UserError(where + ": field \"premise_type\" must be plan or observation, got \"" +
                      p.premise_type + "\"");
    }
    out.push_back(std::move(p));
  });
  if (out.empty()) throw UserError(source + ": no pairs (every line is blank)");
  return out;
}

std::string format_pairs_jsonl(const std::vector<PairRecord>& pairs) {
  std::string out;
  for (const PairRecord& p : pairs) {
    OrderedJson j = {{"task_id", p.task_id}, {"task_type", p.task_type}};
    if (!p.premise_type.empty()) j["premise_type"] = p.premise_type;
    j["premise"] = p.premise;
    j["hypothesis"] = p.hypothesis;
    j["label"] = p.label;
    out += j.dump() + "\n";
  }
  return out;
}

std::vector<PairRecord> parse_labelled_pairs(const std::string& given, const std::string& source) {
  const std::string text = without_bom(given);
  const size_t first = text.find_first_not_of(" \t\r\n");
  if (first != std::string::npos && text[first] == '{') return parse_pairs_jsonl(text, source);
  return parse_pairs_tsv(text, source);
}

TextPairRows parse_two_column_tsv(const std::string& given, const std::string& source) {
  const std::string text = without_bom(given);
  TextPairRows out;
  const auto rows = split_rows(text, source);
  if (rows.empty() || rows[0].second != std::vector<std::string>{"premise", "hypothesis"}) {
    return out;
  }
  out.matched = true;
  for (size_t r = 1; r < rows.size(); ++r) {
    const auto& [line, f] = rows[r];
    if (f.size() != 2) {
      throw UserError(source + ": line " + std::to_string(line) +
                      ": expected 2 tab-separated fields (premise, hypothesis), got " +
                      std::to_string(f.size()));
    }
    out.pairs.emplace_back(f[0], f[1]);
  }
  return out;
}

void write_pairs_tsv(const std::string& path, const std::vector<PairRecord>& pairs) {
  write_file_atomic(path, format_pairs_tsv(pairs));
}

}  // namespace cohex
