#include "core/pair_record.h"

#include <map>
#include <string_view>

#include "core/error.h"
#include "core/file_util.h"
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
  // A UTF-8 byte-order mark (spreadsheet exports write one) is not part of the first column.
  const std::string_view bom = "\xEF\xBB\xBF";
  const std::string text =
      given.compare(0, bom.size(), bom) == 0 ? given.substr(bom.size()) : given;
  const size_t first = text.find_first_not_of(" \t\r\n");
  if (first != std::string::npos && (text[first] == '{' || text[first] == '[')) {
    throw UserError(source +
                    ": expected a split TSV (a tab-separated header task_id, task_type, "
                    "premise_type, premise, hypothesis, label), found JSON");
  }
  auto rows = split_rows(text, source);
  if (rows.empty()) throw UserError(source + ": empty file (expected a header line)");
  const auto& header = rows[0].second;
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

void write_pairs_tsv(const std::string& path, const std::vector<PairRecord>& pairs) {
  write_file_atomic(path, format_pairs_tsv(pairs));
}

}  // namespace cohex
