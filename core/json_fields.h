#pragma once
// Typed reading of JSON objects into option structs, rejecting unknown keys.

#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "core/error.h"

namespace cohex {

using Json = nlohmann::json;
using OrderedJson = nlohmann::ordered_json;

/// Reads the fields of one JSON object into typed variables.
///
/// Every key read is remembered; `finish()` then rejects any key that was not read, listing the
/// valid ones. Errors are UserErrors prefixed with `where` (e.g. "paper.json: train"), so that
/// the message names the file and the key. Typical use:
///
///     JsonFields f(j, "paper.json: train");
///     f.get("epochs", &opts.epochs);
///     f.finish();
class JsonFields {
 public:
  JsonFields(const Json& object, std::string where);

  /// Reads `key` into `*out` if present (leaving the default otherwise).
  template <typename T>
  void get(const std::string& key, T* out) {
    known_.insert(key);
    auto it = object_.find(key);
    if (it == object_.end() || it->is_null()) return;
    *out = convert<T>(*it, key);
  }

  /// Reads `key` into `*out`; a missing key is an error.
  template <typename T>
  void require(const std::string& key, T* out) {
    known_.insert(key);
    auto it = object_.find(key);
    if (it == object_.end()) throw UserError(where_ + ": missing required key \"" + key + "\"");
    *out = convert<T>(*it, key);
  }

  /// The sub-object at `key` (an empty object if absent); a non-object is an error.
  const Json& object(const std::string& key);

  /// Throws a UserError if the object holds a key that no get/require/object call named.
  void finish() const;

  const std::string& where() const { return where_; }

 private:
  template <typename T>
  T convert(const Json& v, const std::string& key) const {
    try {
      check_type<T>(v, key);
      return v.get<T>();
    } catch (const nlohmann::json::exception&) {
      throw UserError(where_ + ": key \"" + key + "\" has the wrong type (got " + v.type_name() +
                      ")");
    }
  }

  template <typename T>
  void check_type(const Json& v, const std::string& key) const {
    bool ok = true;
    if constexpr (std::is_same_v<T, bool>) {
      ok = v.is_boolean();
    } else if constexpr (std::is_integral_v<T>) {
      if (v.is_number() && !holds_integer<T>(v)) {
        throw UserError(where_ + ": key \"" + key + "\" must be an integer from " +
                        std::to_string(std::numeric_limits<T>::min()) + " to " +
                        std::to_string(std::numeric_limits<T>::max()) + " (got " + v.dump() + ")");
      }
      ok = v.is_number();
    } else if constexpr (std::is_floating_point_v<T>) {
      ok = v.is_number();
    } else if constexpr (std::is_same_v<T, std::string>) {
      ok = v.is_string();
    }
    if (!ok) {
      throw UserError(where_ + ": key \"" + key + "\" has the wrong type (got " + v.type_name() +
                      ")");
    }
  }

  // Whether the number `v` is an integer that T holds: an integer in T's range, or a float with
  // no fraction inside it (1e3 for 1000). A float is compared before it is cast, since casting
  // one outside T's range is undefined behaviour (issue 18: found by fuzz/model_config_fuzz.cpp),
  // and an integer outside T's range would wrap.
  template <typename T>
  static bool holds_integer(const Json& v) {
    using Limits = std::numeric_limits<T>;
    if (v.is_number_unsigned()) {
      return v.get<uint64_t>() <= static_cast<uint64_t>(Limits::max());
    }
    if (v.is_number_integer()) {
      const int64_t i = v.get<int64_t>();
      if constexpr (Limits::is_signed) {
        return i >= static_cast<int64_t>(Limits::min()) && i <= static_cast<int64_t>(Limits::max());
      } else {
        return i >= 0 && static_cast<uint64_t>(i) <= static_cast<uint64_t>(Limits::max());
      }
    }
    // [min, 2^digits): both ends are exact in a double; NaN fails both comparisons.
    const double d = v.get<double>();
    return d >= static_cast<double>(Limits::min()) && d < std::ldexp(1.0, Limits::digits) &&
           d == std::trunc(d);
  }

  const Json& object_;
  std::string where_;
  std::set<std::string> known_;
};

/// Parses JSON text; a syntax error becomes a UserError naming `source` and the byte offset.
Json parse_json(const std::string& text, const std::string& source);

/// Reads and parses a JSON file (UserError naming the file on any failure).
Json read_json_file(const std::string& path);

/// Calls `fn(record, where)` for each non-blank line of JSON Lines `text` (a leading UTF-8 BOM
/// skipped); `where` is "SOURCE: line N". A line that is not a JSON object is a UserError naming
/// the line. The one JSON Lines reader of the pairs files (issue 22: one pairs format).
void for_each_json_line(
    const std::string& text,
    const std::string& source,
    const std::function<void(const Json& record, const std::string& where)>& fn);

/// Applies a `--set key.sub=value` override to a JSON document. The value is parsed as JSON when
/// it parses (numbers, booleans, arrays), else taken as a string.
void apply_override(Json* doc, const std::string& assignment);

}  // namespace cohex
