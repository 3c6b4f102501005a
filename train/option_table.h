#pragma once
// One table of fields per option struct: each key is named once, with its type, its one-line
// meaning and how it is read, checked and written, and that table drives the parser (JsonFields,
// unknown keys rejected), the serialiser (the resolved config of run_info.json and of --resume)
// and the config reference (config_reference_markdown).
//
//     FieldTable<TrainOptions> table;
//     table.add("epochs", &TrainOptions::epochs, "passes over the training data",
//               at_least(1));
//     table.read(json, "paper.json: train", &options);   // get, finish, then the checks
//     Json j = table.write(options);

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <functional>
#include <optional>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "core/json_fields.h"

namespace cohex::train {

/// The spellings of an enumerated setting, in the order a message lists them: one table per
/// enum, used both to read and to write it.
template <typename E>
using EnumNames = std::vector<std::pair<E, std::string>>;

/// The spelling of `value` in `names` (every enumerator has one).
template <typename E>
const std::string& enum_name(const EnumNames<E>& names, E value) {
  for (const auto& [v, name] : names) {
    if (v == value) return name;
  }
  return names.front().second;  // unreachable for a complete table
}

/// The enumerator spelt `name`; nullopt when none is.
template <typename E>
std::optional<E> enum_value(const EnumNames<E>& names, const std::string& name) {
  for (const auto& [v, spelling] : names) {
    if (spelling == name) return v;
  }
  return std::nullopt;
}

/// The spellings alone, in table order.
template <typename E>
std::vector<std::string> enum_spellings(const EnumNames<E>& names) {
  std::vector<std::string> out;
  for (const auto& entry : names) out.push_back(entry.second);
  return out;
}

/// One key of a config reference.
struct ConfigKey {
  std::string key;
  std::string type;           // "integer", "number", "boolean", "string", "one of a, b", ...
  std::string default_value;  // the default as JSON text ("" for a required key)
  std::string comment;        // what it means, in one line
};

/// One section of a config reference ("" for the top level).
struct ConfigSection {
  std::string name;
  std::vector<ConfigKey> keys;
};

/// The JSON type of a field of C++ type T, as a reference names it.
template <typename T>
std::string json_type_name() {
  if constexpr (std::is_same_v<T, bool>) {
    return "boolean";
  } else if constexpr (std::is_integral_v<T>) {
    return "integer";
  } else if constexpr (std::is_floating_point_v<T>) {
    return "number";
  } else if constexpr (std::is_same_v<T, std::string>) {
    return "string";
  } else if constexpr (std::is_same_v<T, std::vector<std::string>>) {
    return "array of strings";
  } else {
    return "object";
  }
}

/// A check of a plain field of type T (a range, a non-empty string), run after JsonFields::finish;
/// throws UserError naming f.where() and `key`.
template <typename T>
using FieldCheck = std::function<void(const JsonFields& f, const std::string& key, const T& value)>;

/// The fields of option struct S.
template <typename S>
class FieldTable {
 public:
  /// A check run after every key was read and no unknown key was found; throws UserError.
  using Deferred = std::function<void()>;
  /// Reads the field from `j` through `f` (which remembers the key); may throw at once, and may
  /// return a check to run after JsonFields::finish (empty when there is none).
  using Read = std::function<Deferred(JsonFields& f, const Json& j, S* s)>;
  /// Writes the field's key into `out` (or nothing, for a key written only when set).
  using Write = std::function<void(const S& s, Json* out)>;
  template <typename T>
  using Check = FieldCheck<T>;

  struct Field {
    std::string key;
    std::string type;
    std::string comment;
    Read read;
    Write write;
    bool required = false;
  };

  /// A field read with JsonFields::get (require when `required`) into the member `get(s)`
  /// returns (a member pointer, or a lambda for a nested member), written as its value, and
  /// checked by `check` after finish.
  template <typename T, typename Get>
  FieldTable& add_nested(
      std::string key, Get get, std::string comment, Check<T> check = {}, bool required = false) {
    Field field{key, json_type_name<T>(), std::move(comment), nullptr, nullptr, required};
    field.read = [key, get, check, required](JsonFields& f, const Json&, S* s) -> Deferred {
      T& value = access(get, *s);
      if (required) {
        f.require(key, &value);
      } else {
        f.get(key, &value);
      }
      if (!check) return {};
      return [&f, key, check, &value] { check(f, key, value); };
    };
    field.write = [key, get](const S& s, Json* out) { (*out)[key] = access(get, s); };
    fields_.push_back(std::move(field));
    return *this;
  }

  /// A plain member field (the member pointer's type is the field's).
  template <typename T>
  FieldTable& add(std::string key,
                  T S::*member,
                  std::string comment,
                  Check<T> check = {},
                  bool required = false) {
    return add_nested<T, T S::*>(std::move(key), member, std::move(comment), std::move(check),
                                 required);
  }

  /// An enumerated field: read as a string that must be one of `names` ("must be one of ...",
  /// checked after finish), written as its spelling.
  template <typename E>
  FieldTable& add_enum(std::string key,
                       E S::*member,
                       const EnumNames<E>* names,
                       std::string comment) {
    Field field{key,
                "one of " + fmt::format("{}", fmt::join(enum_spellings(*names), ", ")),
                std::move(comment),
                nullptr,
                nullptr,
                false};
    field.read = [key, member, names](JsonFields& f, const Json&, S* s) -> Deferred {
      std::string spelling = enum_name(*names, s->*member);
      f.get(key, &spelling);
      if (const std::optional<E> value = enum_value(*names, spelling)) {
        s->*member = *value;
        return {};
      }
      return [&f, key, names, spelling] {
        throw KeyError(f.where(), key, fmt::format("key \"{}\"", key),
                       fmt::format(" must be one of {} (got \"{}\")",
                                   fmt::join(enum_spellings(*names), ", "), spelling));
      };
    };
    field.write = [key, member, names](const S& s, Json* out) {
      (*out)[key] = enum_name(*names, s.*member);
    };
    fields_.push_back(std::move(field));
    return *this;
  }

  /// A field with its own reading and writing.
  FieldTable& add_custom(Field field) {
    fields_.push_back(std::move(field));
    return *this;
  }

  /// Reads the object `j` into `*s` (keys absent from `j` keep s's values): every field in table
  /// order, then JsonFields::finish (unknown keys, listing the valid ones), then the fields'
  /// checks in table order. Errors are UserErrors prefixed with `where`.
  void read(const Json& j, const std::string& where, S* s) const {
    JsonFields f(j, where);
    std::vector<Deferred> checks;
    for (const Field& field : fields_) {
      if (Deferred check = field.read(f, j, s)) checks.push_back(std::move(check));
    }
    f.finish();
    for (const Deferred& check : checks) check();
  }

  /// Every field of `s` as a JSON object (the keys in Json's own, sorted, order).
  Json write(const S& s) const {
    Json out = Json::object();
    for (const Field& field : fields_) field.write(s, &out);
    return out;
  }

  /// The reference rows of the fields, with their defaults taken from `defaults`; a key that
  /// write leaves out for `defaults` shows "unset".
  std::vector<ConfigKey> reference(const S& defaults) const {
    const Json written = write(defaults);
    std::vector<ConfigKey> out;
    for (const Field& field : fields_) {
      std::string value = field.required ? "" : "unset";
      if (!field.required && written.contains(field.key)) value = written.at(field.key).dump();
      out.push_back({field.key, field.type, value, field.comment});
    }
    return out;
  }

 private:
  // The member of `s` (S or const S) that `get` names.
  template <typename Get, typename Object>
  static auto& access(const Get& get, Object& s) {
    if constexpr (std::is_member_object_pointer_v<Get>) {
      return s.*get;
    } else {
      return get(s);
    }
  }

  std::vector<Field> fields_;
};

/// The reference as Markdown: per section a table of key, type, default and meaning.
std::string config_reference_markdown(const std::vector<ConfigSection>& sections);

}  // namespace cohex::train
