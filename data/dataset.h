#pragma once
// Reading and writing the authors' triplet datasets (RoboFail_generated*.json,
// CounterFactual_generated.json; paper Sec. IV-A), with every field validated.

#include <string>
#include <vector>

#include "data/triplet.h"

namespace cohex::data {

/// The JSON keys of the authors' schema, in the order their files list them.
extern const std::vector<std::string> kTripletKeys;

/// Parses a dataset: a JSON array of objects with task_id (string), plan_until_failure
/// (non-empty list of strings), action (string), observation (non-empty list of strings),
/// explanation (string), label, L_plan_exp and L_obs_exp (each "E", "N" or "C"), optional
/// comment (string) and optional SRL (a list, kept verbatim). Any other key is kept in
/// Triplet::extra (generated datasets carry e.g. failure_type).
///
/// Every problem is a UserError of one line naming `source`, the 0-based record index (as
/// `jq '.[17]'` counts), the task_id when known, and the field, e.g.
/// `RoboFail.json: record 17 (task_id warmWater-6_x): field "label" must be one of E, N, C,
/// got "Q"`. task_ids must be unique and start with a task type (`boilWater-...`).
std::vector<Triplet> parse_triplets_json(const std::string& text, const std::string& source);

/// Reads and parses a dataset file (see parse_triplets_json); a missing or unreadable file is a
/// UserError naming the path.
std::vector<Triplet> read_triplets_json(const std::string& path);

/// Parses triplets as JSON Lines (`cohex datagen` with a .jsonl output): one record per non-blank
/// line with the fields of parse_triplets_json, task_ids unique. Errors name `source`, the line
/// and the task_id when known, e.g. `s.jsonl: line 3 (task_id boilWater-2): field "label" ...`.
std::vector<Triplet> parse_triplets_jsonl(const std::string& text, const std::string& source);

/// Triplets in either layout, chosen by content (core/file_kind.h), not by name: a JSON array
/// (parse_triplets_json) or JSON Lines (parse_triplets_jsonl). A file of another kind (a CSV, a
/// split TSV, predictions, ...) is a UserError naming the kind found and what `role` (the flag,
/// e.g. "--cf"; may be empty) expects.
std::vector<Triplet> parse_triplets_any(const std::string& text,
                                        const std::string& source,
                                        const std::string& role = "");

/// Reads a triplets file in either layout (parse_triplets_any); a missing path is a UserError
/// "<role> <path>: no such file".
std::vector<Triplet> read_triplets_any(const std::string& path, const std::string& role = "");

/// Checks one triplet as parse_triplets_json would (labels, non-empty lists, task type prefix,
/// `extra` an object whose keys do not shadow the standard ones); `where` prefixes the error.
void validate_triplet(const Triplet& triplet, const std::string& where);

/// Serialises triplets exactly as the authors' files were written (Python's
/// `json.dump(data, f, indent=1)`: one-space indent, ASCII with \u escapes, no final newline):
/// the standard keys in the authors' order, comment and SRL when present, then the `extra`
/// keys. Reading an authors' file and formatting it again gives the same bytes.
std::string format_triplets_json(const std::vector<Triplet>& triplets);

/// One record as format_triplets_json writes it inside the array (each line indented by one
/// space, no separator): "[\n" + elements joined by ",\n" + "\n]" is format_triplets_json.
std::string format_triplet_element(const Triplet& triplet);

/// One record on one line (JSON Lines, ASCII with \u escapes, keys in the same order).
std::string format_triplet_line(const Triplet& triplet);

/// Validates every triplet (including unique task_ids) and writes the file atomically (a
/// temporary sibling renamed into place), so a failure never leaves half a file.
void write_triplets_json(const std::string& path, const std::vector<Triplet>& triplets);

/// As write_triplets_json, as JSON Lines: one format_triplet_line per record, each ending '\n'.
void write_triplets_jsonl(const std::string& path, const std::vector<Triplet>& triplets);

}  // namespace cohex::data
