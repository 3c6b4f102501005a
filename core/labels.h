#pragma once
// Coherence labels of the paper (Sec. III): E (⊨, supported), N (⊭, not supported), C (⊥,
// contradiction), and the rule that composes pair labels into a triplet label.

#include <optional>
#include <string>
#include <vector>

namespace cohex {

/// A coherence label. The numeric order C, E, N is the sorted order of the letters, which is
/// also the order scikit-learn uses for classes and the order of every table cohex writes.
enum class Coherence { kC = 0, kE = 1, kN = 2 };

constexpr int kNumCoherence = 3;

/// "C", "E" or "N".
const char* to_string(Coherence c);

/// The paper's symbol for a class (Sec. III): ⊥ contradiction, ⊨ supported, ⊭ not supported.
const char* coherence_symbol(Coherence c);

/// Parses exactly "E", "N" or "C"; nullopt otherwise.
std::optional<Coherence> parse_coherence(const std::string& s);

/// Maps an NLI label name to a coherence label, case-insensitively: entailment→E, neutral→N,
/// contradiction→C, and the letters E/N/C themselves. nullopt if the name is none of these.
std::optional<Coherence> coherence_from_label_name(const std::string& name);

/// The paper's composition rule (Sec. III-B): ⊥ if any part is ⊥; else ⊨ if any part is ⊨;
/// else ⊭. An empty list composes to N.
Coherence compose(const std::vector<Coherence>& parts);

}  // namespace cohex
