#include "core/labels.h"

#include <algorithm>
#include <cctype>

namespace cohex {

const char* to_string(Coherence c) {
  switch (c) {
    case Coherence::kC:
      return "C";
    case Coherence::kE:
      return "E";
    case Coherence::kN:
      return "N";
  }
  return "?";
}

const char* coherence_symbol(Coherence c) {
  switch (c) {
    case Coherence::kC:
      return "⊥";
    case Coherence::kE:
      return "⊨";
    case Coherence::kN:
      return "⊭";
  }
  return "?";
}

std::optional<Coherence> parse_coherence(const std::string& s) {
  if (s == "C") return Coherence::kC;
  if (s == "E") return Coherence::kE;
  if (s == "N") return Coherence::kN;
  return std::nullopt;
}

std::optional<Coherence> coherence_from_label_name(const std::string& name) {
  std::string lower = name;
  std::transform(lower.begin(), lower.end(), lower.begin(),
                 [](unsigned char ch) { return static_cast<char>(std::tolower(ch)); });
  if (lower == "entailment" || lower == "e") return Coherence::kE;
  if (lower == "neutral" || lower == "n") return Coherence::kN;
  if (lower == "contradiction" || lower == "c") return Coherence::kC;
  return std::nullopt;
}

Coherence compose(const std::vector<Coherence>& parts) {
  bool any_e = false;
  for (Coherence p : parts) {
    if (p == Coherence::kC) return Coherence::kC;
    if (p == Coherence::kE) any_e = true;
  }
  return any_e ? Coherence::kE : Coherence::kN;
}

}  // namespace cohex
