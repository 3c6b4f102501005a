#pragma once
// Typed reading of the fields of a JSON record whose other keys are free (an episode): unlike
// JsonFields (core/json_fields.h), which reads option structs and rejects the keys it did not
// read, nothing is remembered and no key is rejected. Every error is a UserError prefixed with
// `where` that names the field: `WHERE: field "task" is missing`, `WHERE: field "task" must be a
// string, got number`. The readers of records — triplets, pairs, episodes — all use these.

#include <string>

#include "core/error.h"
#include "core/json_fields.h"

namespace cohex::record {

/// The value at `key`; missing is an error (null is a value).
inline const Json& field(const Json& obj, const std::string& key, const std::string& where) {
  auto it = obj.find(key);
  if (it == obj.end()) throw UserError(where + ": field \"" + key + "\" is missing");
  return *it;
}

/// A string at `key` (missing or not a string: an error).
inline std::string string_field(const Json& obj, const std::string& key, const std::string& where) {
  const Json& v = field(obj, key, where);
  if (!v.is_string()) {
    throw UserError(where + ": field \"" + key + "\" must be a string, got " + v.type_name());
  }
  return v.get<std::string>();
}

/// A string at `key`, "" when it is missing or null.
inline std::string optional_string(const Json& obj,
                                   const std::string& key,
                                   const std::string& where) {
  auto it = obj.find(key);
  if (it == obj.end() || it->is_null()) return "";
  return string_field(obj, key, where);
}

/// An integer at `key` (missing or not an integer: an error).
inline int int_field(const Json& obj, const std::string& key, const std::string& where) {
  const Json& v = field(obj, key, where);
  if (!v.is_number_integer()) {
    throw UserError(where + ": field \"" + key + "\" must be an integer, got " + v.type_name());
  }
  return v.get<int>();
}

/// A boolean at `key`, `fallback` when it is missing or null. A string there is a UserError,
/// not the nlohmann type_error that Json::value would throw (fuzz/regressions/episode/ holds
/// such inputs).
inline bool optional_bool(const Json& obj,
                          const std::string& key,
                          bool fallback,
                          const std::string& where) {
  auto it = obj.find(key);
  if (it == obj.end() || it->is_null()) return fallback;
  if (!it->is_boolean()) {
    throw UserError(where + ": field \"" + key + "\" must be true or false, got " +
                    it->type_name());
  }
  return it->get<bool>();
}

/// An array at `key` (missing or not an array: an error).
inline const Json& array_field(const Json& obj, const std::string& key, const std::string& where) {
  const Json& v = field(obj, key, where);
  if (!v.is_array()) {
    throw UserError(where + ": field \"" + key + "\" must be an array, got " + v.type_name());
  }
  return v;
}

}  // namespace cohex::record
