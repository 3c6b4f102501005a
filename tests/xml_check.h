#pragma once
// A small XML well-formedness checker for tests (SVG output): no external parser needed.

#include <cctype>
#include <string>
#include <vector>

namespace cohex::testing {

/// Checks that `doc` is a well-formed XML document: an optional <?xml ...?> prolog, comments,
/// one root element, properly nested and closed tags, attributes name="value" or name='value'
/// (no duplicates, no '<' inside), and only the five predefined or numeric entity references.
/// Returns "" when well formed, else a description of the first problem and its offset.
/// On success `*root` (if given) receives the root element's name.
inline std::string xml_well_formedness_error(const std::string& doc, std::string* root = nullptr) {
  size_t i = 0;
  const size_t n = doc.size();
  auto fail = [&](const std::string& what) { return what + " at offset " + std::to_string(i); };
  auto is_name_start = [](char c) {
    return std::isalpha(static_cast<unsigned char>(c)) || c == '_' || c == ':' ||
           static_cast<unsigned char>(c) >= 0x80;
  };
  auto is_name_char = [&](char c) {
    return is_name_start(c) || std::isdigit(static_cast<unsigned char>(c)) || c == '-' || c == '.';
  };
  auto read_name = [&]() {
    size_t start = i;
    if (i < n && is_name_start(doc[i])) {
      while (i < n && is_name_char(doc[i])) ++i;
    }
    return doc.substr(start, i - start);
  };
  auto skip_space = [&]() {
    while (i < n && std::isspace(static_cast<unsigned char>(doc[i]))) ++i;
  };
  // Validates one entity reference starting at doc[i] == '&'; advances past it.
  auto entity = [&]() -> bool {
    size_t semi = doc.find(';', i);
    if (semi == std::string::npos || semi - i > 10) return false;
    std::string ref = doc.substr(i + 1, semi - i - 1);
    bool ok = ref == "amp" || ref == "lt" || ref == "gt" || ref == "quot" || ref == "apos";
    if (!ok && ref.size() > 1 && ref[0] == '#') {
      bool hex = ref[1] == 'x';
      std::string digits = ref.substr(hex ? 2 : 1);
      ok = !digits.empty();
      for (char c : digits) {
        ok &= hex ? std::isxdigit(static_cast<unsigned char>(c)) != 0
                  : std::isdigit(static_cast<unsigned char>(c)) != 0;
      }
    }
    i = semi + 1;
    return ok;
  };

  if (doc.compare(0, 5, "<?xml") == 0) {
    size_t end = doc.find("?>");
    if (end == std::string::npos) return fail("unterminated XML declaration");
    i = end + 2;
  }
  std::vector<std::string> open;
  bool seen_root = false;
  while (i < n) {
    if (doc[i] == '<') {
      if (doc.compare(i, 4, "<!--") == 0) {
        size_t end = doc.find("-->", i + 4);
        if (end == std::string::npos) return fail("unterminated comment");
        i = end + 3;
        continue;
      }
      if (doc.compare(i, 2, "<!") == 0 || doc.compare(i, 2, "<?") == 0) {
        return fail("unexpected declaration or processing instruction");
      }
      if (doc.compare(i, 2, "</") == 0) {
        i += 2;
        std::string name = read_name();
        skip_space();
        if (i >= n || doc[i] != '>') return fail("malformed end tag");
        ++i;
        if (open.empty() || open.back() != name) return fail("mismatched end tag </" + name + ">");
        open.pop_back();
        continue;
      }
      ++i;
      if (open.empty() && seen_root) return fail("second root element");
      std::string name = read_name();
      if (name.empty()) return fail("missing element name");
      if (open.empty()) {
        seen_root = true;
        if (root) *root = name;
      }
      std::vector<std::string> attrs;
      while (true) {
        bool had_space = i < n && std::isspace(static_cast<unsigned char>(doc[i]));
        skip_space();
        if (i >= n) return fail("unterminated tag <" + name);
        if (doc[i] == '>') {
          ++i;
          open.push_back(name);
          break;
        }
        if (doc.compare(i, 2, "/>") == 0) {
          i += 2;
          break;
        }
        if (!had_space) return fail("attributes must be separated by space");
        std::string attr = read_name();
        if (attr.empty()) return fail("bad attribute name in <" + name);
        for (const std::string& a : attrs) {
          if (a == attr) return fail("duplicate attribute " + attr);
        }
        attrs.push_back(attr);
        skip_space();
        if (i >= n || doc[i] != '=') return fail("attribute " + attr + " without '='");
        ++i;
        skip_space();
        if (i >= n || (doc[i] != '"' && doc[i] != '\'')) return fail("unquoted attribute " + attr);
        char quote = doc[i++];
        while (i < n && doc[i] != quote) {
          if (doc[i] == '<') return fail("'<' in attribute " + attr);
          if (doc[i] == '&') {
            if (!entity()) return fail("bad entity in attribute " + attr);
          } else {
            ++i;
          }
        }
        if (i >= n) return fail("unterminated attribute " + attr);
        ++i;
      }
      continue;
    }
    if (doc[i] == '&') {
      if (!entity()) return fail("bad entity reference");
      continue;
    }
    if (open.empty() && !std::isspace(static_cast<unsigned char>(doc[i]))) {
      return fail("text outside the root element");
    }
    if (doc[i] == '>' && doc.compare(i >= 2 ? i - 2 : 0, 3, "]]>") == 0) {
      return fail("']]>' in text");
    }
    ++i;
  }
  if (!seen_root) return "no root element";
  if (!open.empty()) return "unclosed element <" + open.back() + ">";
  return "";
}

}  // namespace cohex::testing
