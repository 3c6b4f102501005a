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
#include <utility>
#include <vector>

#include "core/error.h"

namespace cohex {

using Json = nlohmann::json;
using OrderedJson = nlohmann::ordered_json;

/// A UserError about one key of a JSON object (unknown, of the wrong type, out of range), as
/// JsonFields throws it: what() is "WHERE: PROBLEM", e.g. `paper.json: train: unknown key
/// "epoch"; did you mean "epochs"?`. where() and key() let a caller that put the key into the
/// document (a --set override, apply_overrides) name itself instead of the file.
class KeyError : public UserError {
 public:
  /// `head` starts the problem ("unknown key \"epoch\"", "key \"epochs\""), `tail` ends it
  /// ("; did you mean ...", " has the wrong type (got string)").
  KeyError(std::string where, std::string key, std::string head, std::string tail)
      : UserError(where + ": " + head + tail),
        where_(std::move(where)),
        key_(std::move(key)),
        head_(std::move(head)),
        tail_(std::move(tail)) {}
  const std::string& where() const { return where_; }
  const std::string& key() const { return key_; }
  /// The problem with `context` between its head and its tail: `unknown key "epoch" in train;
  /// did you mean "epochs"?` for context " in train".
  std::string problem(const std::string& context) const { return head_ + context + tail_; }

 private:
  std::string where_, key_, head_, tail_;
};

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
    if (it == object_.end())
      throw KeyError(where_, key, "missing required key \"" + key + "\"", "");
    *out = convert<T>(*it, key);
  }

  /// The sub-object at `key` (an empty object if absent); a non-object is an error.
  const Json& object(const std::string& key);

  /// Throws a KeyError if the object holds a key that no get/require/object call named, with
  /// the valid key nearest to it (core/suggest.h), when one is near, and all of them.
  void finish() const;

  const std::string& where() const { return where_; }

 private:
  template <typename T>
  T convert(const Json& v, const std::string& key) const {
    try {
      check_type<T>(v, key);
      return v.get<T>();
    } catch (const nlohmann::json::exception&) {
      throw wrong_type(v, key);
    }
  }

  template <typename T>
  void check_type(const Json& v, const std::string& key) const {
    bool ok = true;
    if constexpr (std::is_same_v<T, bool>) {
      ok = v.is_boolean();
    } else if constexpr (std::is_integral_v<T>) {
      if (v.is_number() && !holds_integer<T>(v)) {
        throw KeyError(where_, key, "key \"" + key + "\"",
                       " must be an integer from " + std::to_string(std::numeric_limits<T>::min()) +
                           " to " + std::to_string(std::numeric_limits<T>::max()) + " (got " +
                           v.dump() + ")");
      }
      ok = v.is_number();
    } else if constexpr (std::is_floating_point_v<T>) {
      ok = v.is_number();
    } else if constexpr (std::is_same_v<T, std::string>) {
      ok = v.is_string();
    }
    if (!ok) throw wrong_type(v, key);
  }

  KeyError wrong_type(const Json& v, const std::string& key) const {
    return KeyError(where_, key, "key \"" + key + "\"",
                    std::string(" has the wrong type (got ") + v.type_name() + ")");
  }

  // Whether the number `v` is an integer that T holds: an integer in T's range, or a float with
  // no fraction inside it (1e3 for 1000). A float is compared before it is cast, since casting
  // one outside T's range is undefined behaviour (found by fuzz/model_config_fuzz.cpp),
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
/// the line. The one JSON Lines reader of the pairs files (one pairs format everywhere).
void for_each_json_line(
    const std::string& text,
    const std::string& source,
    const std::function<void(const Json& record, const std::string& where)>& fn);

/// Applies a `--set key.sub=value` override to a JSON document. The value is parsed as JSON when
/// it parses (numbers, booleans, arrays), else taken as a string.
void apply_override(Json* doc, const std::string& assignment);

/// For parse_with_overrides: throws the error `e` as the override's when one of `overrides`
/// names e's key at e's place in a document read from `source`; returns otherwise.
void throw_if_from_override(const KeyError& e,
                            const std::vector<std::string>& overrides,
                            const std::string& source);

/// Applies the `--set` overrides to `*doc` in order (apply_override) and returns `parse()`. A
/// KeyError about a key an override put there (`parse` reading the document as JsonFields with
/// paths "SOURCE: section: ...") names the override instead of the file: `--set train.epoch=1:
/// unknown key "epoch" in train; did you mean "epochs"?`. Every other error passes unchanged,
/// so a key of the file itself is still blamed on the file.
template <typename Parse>
auto parse_with_overrides(Json* doc,
                          const std::vector<std::string>& overrides,
                          const std::string& source,
                          Parse&& parse) -> decltype(parse()) {
  for (const std::string& o : overrides) apply_override(doc, o);
  try {
    return parse();
  } catch (const KeyError& e) {
    throw_if_from_override(e, overrides, source);
    throw;
  }
}

}  // namespace cohex
