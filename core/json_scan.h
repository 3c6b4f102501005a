#pragma once
// Scanning JSON text without parsing it: where its brackets are, outside strings.

#include <cstddef>
#include <string>

namespace cohex {

/// Calls `on_bracket(i, c)` for each '{', '}', '[' and ']' of `text` from `begin` on that is not
/// inside a JSON string (a backslash in a string escapes the character after it), in order, until
/// it returns false. The text need not be valid JSON: unbalanced brackets are reported as found.
template <typename OnBracket>
void for_each_json_bracket(const std::string& text, size_t begin, OnBracket&& on_bracket) {
  bool in_string = false;
  for (size_t i = begin; i < text.size(); ++i) {
    const char c = text[i];
    if (in_string) {
      if (c == '\\') {
        ++i;
      } else if (c == '"') {
        in_string = false;
      }
    } else if (c == '"') {
      in_string = true;
    } else if (c == '{' || c == '}' || c == '[' || c == ']') {
      if (!on_bracket(i, c)) return;
    }
  }
}

}  // namespace cohex
