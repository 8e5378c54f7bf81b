// "Did you mean ...?" for misspelt keys and enum values.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace rime::scene {

// Damerau-Levenshtein distance in its optimal-string-alignment form: the
// fewest insertions, deletions, substitutions and swaps of adjacent
// characters turning a into b (a swapped pair is not edited again). Typing
// slips are mostly these four, so "cuont" is one edit from "count".
int editDistance(std::string_view a, std::string_view b);

// The candidate closest to `word`, compared case-insensitively, when it is
// close enough to be a likely slip: at most 1 edit for words of up to 3
// characters (which must also share the first letter: "gpu" is no slip
// for "cpu"), 2 up to 6, 3 beyond. Ties go to the earliest candidate, so
// callers list candidates in declaration order. An exact match is not a
// suggestion (nullopt).
std::optional<std::string> closestMatch(std::string_view word,
                                        const std::vector<std::string>& candidates);

}  // namespace rime::scene
