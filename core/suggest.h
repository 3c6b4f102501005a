#pragma once
// "Did you mean ...?" for a mistyped command, flag or config key: the closest valid spelling by
// edit distance.

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

namespace cohex {

/// The Levenshtein distance of `a` and `b`: the fewest single-character insertions, deletions
/// and substitutions that turn one into the other.
size_t edit_distance(std::string_view a, std::string_view b);

/// The candidate `word` most likely meant, or "" when none is close enough. Close enough: an
/// edit distance of at most max(2, a third of `word`'s length) and smaller than `word` itself
/// (so "x" suggests nothing), compared case-insensitively; failing that, the one candidate that
/// `word` (3 characters or more) is a prefix of. Ties go to the earlier candidate. A candidate
/// equal to `word` is never suggested.
std::string closest_match(const std::string& word, const std::vector<std::string>& candidates);

/// "; did you mean <quote>S<quote>?" for closest_match's S, or "" when there is none: the tail
/// of an "unknown ..." message.
std::string did_you_mean(const std::string& word,
                         const std::vector<std::string>& candidates,
                         char quote = '\'');

}  // namespace cohex
