#pragma once
// Generator fidelity: how close a generated dataset is to a reference one
// (the authors' CounterFactual file) — per failure family, the share of the reference's
// explanation, plan-step and observation sentences whose skeleton the generated data also has,
// next to the pair-label distributions of both (`cohex data compare`).
//
// A skeleton is a sentence with its object, receptacle, task and action words replaced by
// slots: "Robot could not pick up pot because egg is blocking pot" → "Robot could not <act>
// <obj> because <obj> is blocking <obj>". Object names come from the world model's catalogue
// and from the observation sentences of both files (the authors' scenes name objects outside
// the catalogue: "side table", "wine bottle").

#include <string>
#include <vector>

#include "data/stats.h"
#include "data/triplet.h"

namespace cohex::generator {

using data::CountTable;
using data::Triplet;

/// The words a skeleton replaces by slots.
struct SkeletonLexicon {
  std::vector<std::string> objects;  // display names ("stove burner"), longest first
  std::vector<std::string> tasks;    // task names ("boil water"), longest first
};

/// The lexicon for a set of datasets: the catalogue's display names (with ordinals for
/// numbered ones), the objects the datasets' observation sentences name, and their task names.
SkeletonLexicon skeleton_lexicon(const std::vector<const std::vector<Triplet>*>& datasets);

/// The skeleton of a sentence: REFLECT action tuples ("(put_in, Mug, CoffeeMachine)") become
/// "(<act>, <obj>...)", task names "<task>", object names (ordinal included, whole words,
/// case-insensitive) "<obj>", plan verbs ("pick up", "put", "move to", "turn on", ...) and
/// REFLECT action names ("put_in") "<act>".
std::string sentence_skeleton(const std::string& sentence, const SkeletonLexicon& lexicon);

/// Coverage of one family: how many of the reference's sentences have a skeleton that the
/// generated data has in the same family (explanations) or anywhere (plan steps, observation
/// sentences, which no family owns).
struct FamilyCoverage {
  std::string family;                  // "dropped_e"; "all" for the total row
  long long explanations = 0;          // reference records of the family
  long long explanations_covered = 0;  // ... whose explanation skeleton is generated
  long long plan_steps = 0;            // plan steps of those records
  long long plan_steps_covered = 0;    // ... whose skeleton is generated
  long long observations = 0;          // observation sentences of those records
  long long observations_covered = 0;  // ... whose skeleton is generated
};

/// What `cohex data compare` reports.
struct FidelityReport {
  std::string reference_source;
  std::string generated_source;
  std::vector<FamilyCoverage> coverage;  // per family (sorted), then "all"
  std::vector<CountTable> label_tables;  // family_comparison_tables(generated, reference)
  std::vector<std::string> uncovered;    // the most frequent reference explanation skeletons
                                         // that are not generated ("14 × family: skeleton")
  std::vector<std::string> uncovered_sentences;  // the same for plan steps and observations
  long long generated_records = 0;               // triplets of the generated dataset
};

/// Compares `generated` with `reference`.
FidelityReport compare_datasets(const std::vector<Triplet>& reference,
                                const std::vector<Triplet>& generated,
                                const std::string& reference_source,
                                const std::string& generated_source);

/// Plain text: the coverage table (counts and percentages), the uncovered skeletons, the label
/// tables.
std::string format_fidelity_text(const FidelityReport& report);

/// {"reference", "generated", "coverage": {family: {...counts, "*_share"}}, "uncovered": [...]}.
std::string format_fidelity_json(const FidelityReport& report);

}  // namespace cohex::generator
