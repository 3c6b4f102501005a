#include "model/unicode.h"

#include <gtest/gtest.h>

namespace cohex::model::unicode {
namespace {

// Values from Python 3.11's unicodedata / str methods.
TEST(Unicode, Categories) {
  EXPECT_EQ(char_class(U'a'), CharClass::kLetter);
  EXPECT_EQ(char_class(U'é'), CharClass::kLetter);
  EXPECT_EQ(char_class(U'日'), CharClass::kLetter);  // Lo
  EXPECT_EQ(char_class(U'ʰ'), CharClass::kLetter);   // Lm
  EXPECT_EQ(char_class(U'7'), CharClass::kNumber);
  EXPECT_EQ(char_class(U'½'), CharClass::kNumber);  // No
  EXPECT_EQ(char_class(U'Ⅻ'), CharClass::kNumber);  // Nl
  EXPECT_EQ(char_class(U'\u0301'), CharClass::kNonspacingMark);
  EXPECT_EQ(char_class(U'\u0903'), CharClass::kOtherMark);  // Mc
  EXPECT_EQ(char_class(U'—'), CharClass::kPunctuation);     // Pd
  EXPECT_EQ(char_class(U'“'), CharClass::kPunctuation);     // Pi
  EXPECT_EQ(char_class(U'¿'), CharClass::kPunctuation);     // Po
  EXPECT_EQ(char_class(U'$'), CharClass::kSymbol);          // Sc
  EXPECT_EQ(char_class(U'^'), CharClass::kSymbol);          // Sk
  EXPECT_EQ(char_class(U'€'), CharClass::kSymbol);
  EXPECT_EQ(char_class(U' '), CharClass::kSpaceSeparator);
  EXPECT_EQ(char_class(U'\u00A0'), CharClass::kSpaceSeparator);
  EXPECT_EQ(char_class(U'\u2028'), CharClass::kOtherSeparator);
  EXPECT_EQ(char_class(U'\t'), CharClass::kOther);      // Cc
  EXPECT_EQ(char_class(U'\u200B'), CharClass::kOther);  // Cf
  EXPECT_EQ(char_class(0x0378), CharClass::kOther);     // unassigned (Cn)
  EXPECT_EQ(char_class(0xE000), CharClass::kOther);     // private use (Co)
  EXPECT_EQ(char_class(0x10FFFF), CharClass::kOther);
  EXPECT_EQ(char_class(0x110000), CharClass::kOther);
}

TEST(Unicode, Utf8RoundTripAndInvalidBytes) {
  const std::string text = "a\u00e9\u20ac\U0001F600";
  std::u32string cps = decode_utf8(text);
  EXPECT_EQ(cps, (std::u32string{U'a', 0xE9, 0x20AC, 0x1F600}));
  EXPECT_EQ(encode_utf8(cps), text);
  // A lone continuation byte, a truncated 3-byte sequence, an overlong lead: one U+FFFD each
  // (Python's "replace" handler).
  EXPECT_EQ(decode_utf8("x\x80y"), (std::u32string{U'x', 0xFFFD, U'y'}));
  EXPECT_EQ(decode_utf8("x\xe2\x82y"), (std::u32string{U'x', 0xFFFD, U'y'}));
  EXPECT_EQ(decode_utf8("\xc0\xaf"), (std::u32string{0xFFFD, 0xFFFD}));
  EXPECT_EQ(decode_utf8("\xed\xa0\x80"), (std::u32string{0xFFFD, 0xFFFD, 0xFFFD}));  // surrogate
}

TEST(Unicode, Spaces) {
  for (char32_t c : {U' ', U'\t', U'\n', U'\r', U'\v', U'\f', char32_t{0x85}, char32_t{0xA0},
                     char32_t{0x2003}, char32_t{0x3000}, char32_t{0x2029}}) {
    EXPECT_TRUE(is_python_space(c)) << static_cast<uint32_t>(c);
    EXPECT_TRUE(is_regex_space(c)) << static_cast<uint32_t>(c);
  }
  EXPECT_TRUE(is_python_space(0x1F));  // str.isspace() counts the information separators
  EXPECT_FALSE(is_regex_space(0x1F));
  EXPECT_FALSE(is_python_space(0x200B));  // zero width space is Cf, not whitespace
  EXPECT_FALSE(is_python_space(U'x'));
}

TEST(Unicode, Lower) {
  EXPECT_EQ(to_lower(U"ABC xyz ÀÉÎ Ωmega ŸŁŽ ДЖ"), U"abc xyz àéî ωmega ÿłž дж");
  EXPECT_EQ(to_lower(U"\u0130"), U"i\u0307");  // İ
  EXPECT_EQ(to_lower(U"ΣΑΣ"), U"σασ");         // per character: no final sigma
  EXPECT_EQ(to_lower(U"ǅ"), U"ǆ");             // titlecase digraph
  EXPECT_EQ(to_lower(U"Ⅻ"), U"ⅻ");
  EXPECT_EQ(to_lower(U"ß1!"), U"ß1!");
}

TEST(Unicode, StripAccents) {
  EXPECT_EQ(strip_accents(U"Café naïve Ångström œ ñ"), U"Cafe naive Angstrom œ n");
  EXPECT_EQ(strip_accents(U"e\u0301"), U"e");              // combining mark dropped
  EXPECT_EQ(strip_accents(U"ǖ"), U"u");                    // two marks
  EXPECT_EQ(strip_accents(U"ắ"), U"a");                    // Vietnamese, Latin Extended Additional
  EXPECT_EQ(strip_accents(U"ά"), U"α");                    // Greek tonos
  EXPECT_EQ(strip_accents(U"й"), U"и");                    // Cyrillic short i
  EXPECT_EQ(strip_accents(U"한"), U"\u1112\u1161\u11AB");  // Hangul to conjoining jamo
  EXPECT_EQ(strip_accents(U"\u212B"), U"A");  // Ångström sign: singleton decomposition
  EXPECT_EQ(strip_accents(U"ﬁ½"), U"ﬁ½");     // compatibility forms are not NFD
}

}  // namespace
}  // namespace cohex::model::unicode
