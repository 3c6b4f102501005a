#pragma once
// The template matcher behind text_reader (internal to text_reader*.cpp): a template is text
// with typed slots, "{o:b} is blocking {o:t}", matched case-insensitively against a whole
// sentence in every way its literals allow; each slot's text is then read by its type.
//
// Slot types: o an object the catalogue knows; p an object of a premise (unknown names allowed,
// ReaderOptions); a a plan-text action ("put pot in sink"); g a gerund action ("putting pot in
// sink"); t REFLECT's form ("(put_in, Pot, Sink)"); k an action name and its object ("put_in
// pot"); n a clock time ("00:41"); x, s and c free text (a task or lead-in, a state list, a
// cause clause), read by the caller.

#include <map>
#include <string>
#include <vector>

#include "rules/actions.h"
#include "rules/text_reader.h"

namespace cohex::rules::text_match {

/// One slot bound to a stretch of the text.
struct Bound {
  char type = 0;     // the slot type
  std::string name;  // the slot's name in the template
  std::string raw;   // the text it took
};

/// The slots of one match, read by type.
struct Slots {
  std::map<std::string, std::string> objects;  // o and p slots: object ids
  std::map<std::string, Action> actions;       // a, g, t, k slots
  std::map<std::string, std::string> text;     // x, s, c slots: as written
};

/// Every way `pattern` matches the whole of `text` (literals compared case-insensitively).
std::vector<std::vector<Bound>> match(const std::string& pattern, const std::string& text);

/// Reads one bound slot into `slots`; false when its text is not of the slot's type.
bool parse_slot(const Bound& bound, const ReaderOptions& options, Slots* slots);

/// Whitespace runs as one space, trimmed.
std::string squeeze(const std::string& s);

/// Without trailing periods and spaces.
std::string strip_final_periods(std::string s);

/// Splits at commas outside parentheses, each part squeezed.
std::vector<std::string> split_top_level(const std::string& text);

}  // namespace cohex::rules::text_match
