#include "model/unicode.h"

#include <algorithm>
#include <cstdint>
#include <iterator>

namespace cohex::model::unicode {
namespace {

struct LowerRun {
  uint32_t first;   // first code point of the run
  uint32_t count;   // number of code points mapped
  int32_t delta;    // lower(cp) - cp
  uint32_t stride;  // 1 or 2 (alternating upper/lower blocks)
};

struct StripSingle {
  uint32_t cp;
  uint32_t base;
};

struct StripMulti {
  uint32_t cp;
  uint32_t kept[3];  // 0-terminated when shorter
};

// The generated tables initialise each entry's array member flat ({cp, a, b, c}), which C++
// allows; clang's -Wmissing-braces would flag every entry.
#if defined(__clang__)
#pragma clang diagnostic push
#pragma clang diagnostic ignored "-Wmissing-braces"
#endif
#include "model/unicode_data.inc"
#if defined(__clang__)
#pragma clang diagnostic pop
#endif

constexpr uint32_t kClassBits = 5;

// Hangul syllables decompose algorithmically (Unicode §3.12) into conjoining jamo, none of which
// is a mark, so NFD-minus-Mn yields the jamo.
constexpr char32_t kHangulBase = 0xAC00, kHangulLast = 0xD7A3;
constexpr char32_t kLBase = 0x1100, kVBase = 0x1161, kTBase = 0x11A7;
constexpr int kVCount = 21, kTCount = 28;

}  // namespace

CharClass char_class(char32_t cp) {
  if (cp > 0x10FFFF) return CharClass::kOther;
  // The last run starting at or before cp.
  uint32_t key = (static_cast<uint32_t>(cp) << kClassBits) | ((1u << kClassBits) - 1);
  const uint32_t* it = std::upper_bound(std::begin(kCategoryRuns), std::end(kCategoryRuns), key);
  return static_cast<CharClass>(*(it - 1) & ((1u << kClassBits) - 1));
}

std::u32string decode_utf8(const std::string& text) {
  std::u32string out;
  out.reserve(text.size());
  const auto* s = reinterpret_cast<const unsigned char*>(text.data());
  size_t n = text.size(), i = 0;
  while (i < n) {
    unsigned char b = s[i];
    if (b < 0x80) {
      out.push_back(b);
      ++i;
      continue;
    }
    int len = 0;
    char32_t cp = 0;
    unsigned char lo = 0x80, hi = 0xBF;  // valid range of the second byte
    if (b >= 0xC2 && b <= 0xDF) {
      len = 2, cp = b & 0x1F;
    } else if (b >= 0xE0 && b <= 0xEF) {
      len = 3, cp = b & 0x0F;
      if (b == 0xE0) lo = 0xA0;
      if (b == 0xED) hi = 0x9F;  // no surrogates
    } else if (b >= 0xF0 && b <= 0xF4) {
      len = 4, cp = b & 0x07;
      if (b == 0xF0) lo = 0x90;
      if (b == 0xF4) hi = 0x8F;
    } else {
      out.push_back(0xFFFD);
      ++i;
      continue;
    }
    // One U+FFFD per maximal ill-formed subpart (Unicode §3.9, what Python does).
    size_t j = i + 1;
    bool ok = true;
    for (int k = 1; k < len; ++k, ++j) {
      unsigned char c = j < n ? s[j] : 0;
      unsigned char klo = k == 1 ? lo : 0x80, khi = k == 1 ? hi : 0xBF;
      if (j >= n || c < klo || c > khi) {
        ok = false;
        break;
      }
      cp = (cp << 6) | (c & 0x3F);
    }
    out.push_back(ok ? cp : 0xFFFD);
    i = j;
  }
  return out;
}

void append_utf8(char32_t cp, std::string* out) {
  if (cp < 0x80) {
    out->push_back(static_cast<char>(cp));
  } else if (cp < 0x800) {
    out->push_back(static_cast<char>(0xC0 | (cp >> 6)));
    out->push_back(static_cast<char>(0x80 | (cp & 0x3F)));
  } else if (cp < 0x10000) {
    out->push_back(static_cast<char>(0xE0 | (cp >> 12)));
    out->push_back(static_cast<char>(0x80 | ((cp >> 6) & 0x3F)));
    out->push_back(static_cast<char>(0x80 | (cp & 0x3F)));
  } else {
    out->push_back(static_cast<char>(0xF0 | (cp >> 18)));
    out->push_back(static_cast<char>(0x80 | ((cp >> 12) & 0x3F)));
    out->push_back(static_cast<char>(0x80 | ((cp >> 6) & 0x3F)));
    out->push_back(static_cast<char>(0x80 | (cp & 0x3F)));
  }
}

std::string encode_utf8(const std::u32string& text) {
  std::string out;
  out.reserve(text.size());
  for (char32_t cp : text) append_utf8(cp, &out);
  return out;
}

bool is_regex_space(char32_t cp) {
  return (cp >= 0x09 && cp <= 0x0D) || cp == 0x20 || cp == 0x85 || cp == 0xA0 || cp == 0x1680 ||
         (cp >= 0x2000 && cp <= 0x200A) || cp == 0x2028 || cp == 0x2029 || cp == 0x202F ||
         cp == 0x205F || cp == 0x3000;
}

bool is_python_space(char32_t cp) {
  // CPython's _PyUnicode_IsWhitespace: White_Space plus the information separators 0x1C-0x1F.
  return is_regex_space(cp) || (cp >= 0x1C && cp <= 0x1F);
}

namespace {

char32_t lower_one(char32_t cp) {
  if (cp < 0x80) return (cp >= 'A' && cp <= 'Z') ? cp + 32 : cp;
  auto it = std::upper_bound(std::begin(kLowerRuns), std::end(kLowerRuns), cp,
                             [](char32_t c, const LowerRun& r) { return c < r.first; });
  if (it == std::begin(kLowerRuns)) return cp;
  const LowerRun& r = *(it - 1);
  uint32_t off = cp - r.first;
  if (off % r.stride == 0 && off / r.stride < r.count) return cp + r.delta;
  return cp;
}

}  // namespace

std::u32string to_lower(const std::u32string& text) {
  std::u32string out;
  out.reserve(text.size());
  for (char32_t cp : text) {
    if (cp == 0x130) {  // İ lowers to i + combining dot above (SpecialCasing.txt)
      out += U"i\u0307";
    } else {
      out.push_back(lower_one(cp));
    }
  }
  return out;
}

std::u32string strip_accents(const std::u32string& text) {
  std::u32string out;
  out.reserve(text.size());
  for (char32_t cp : text) {
    if (cp < 0xC0) {  // nothing below U+00C0 decomposes or is a mark
      out.push_back(cp);
      continue;
    }
    if (cp >= kHangulBase && cp <= kHangulLast) {
      int s = static_cast<int>(cp - kHangulBase);
      out.push_back(kLBase + s / (kVCount * kTCount));
      out.push_back(kVBase + (s % (kVCount * kTCount)) / kTCount);
      if (s % kTCount != 0) out.push_back(kTBase + s % kTCount);
      continue;
    }
    if (char_class(cp) == CharClass::kNonspacingMark) continue;
    auto single = std::lower_bound(std::begin(kStripSingle), std::end(kStripSingle), cp,
                                   [](const StripSingle& e, char32_t c) { return e.cp < c; });
    if (single != std::end(kStripSingle) && single->cp == cp) {
      out.push_back(single->base);
      continue;
    }
    auto multi = std::lower_bound(std::begin(kStripMulti), std::end(kStripMulti), cp,
                                  [](const StripMulti& e, char32_t c) { return e.cp < c; });
    if (multi != std::end(kStripMulti) && multi->cp == cp) {
      for (uint32_t k : multi->kept) {
        if (k != 0) out.push_back(k);
      }
      continue;
    }
    out.push_back(cp);
  }
  return out;
}

}  // namespace cohex::model::unicode
