// Small string helpers shared by the parsers.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace lcagent {

// ASCII lower-case copy.
std::string ToLower(std::string_view s);

// Copy without leading/trailing whitespace.
std::string Trim(std::string_view s);

// Splits on runs of whitespace; no empty tokens.
std::vector<std::string> SplitWords(std::string_view s);

// Joins with a separator.
std::string Join(const std::vector<std::string>& parts, std::string_view sep);

// "[2, 3, 32, 32]": a tensor or dataset shape in error messages.
std::string ShapeText(const std::vector<int64_t>& shape);

// Levenshtein distance (insertions, deletions, substitutions of bytes).
int EditDistance(std::string_view a, std::string_view b);
// The candidate nearest `word` by EditDistance when it is within max(2, |word| / 3) edits (a typo,
// not another word), else "". Ties go to the first candidate.
std::string ClosestName(std::string_view word, const std::vector<std::string>& candidates);

}  // namespace lcagent
