// Small helpers for line-oriented text parsers: every parser reports "file:line: ...".
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace rsslam {

// Splits on any run of spaces, tabs, commas (when `commas`) and trailing '\r'.
std::vector<std::string> SplitFields(std::string_view line, bool commas = false);

// Strict number parsing: the whole field must be a finite number, else InputError(file, line).
double ParseFiniteDouble(const std::string& field, const std::string& file, int line,
                         const std::string& what);
long long ParseInteger(const std::string& field, const std::string& file, int line,
                       const std::string& what);

// Strips leading/trailing whitespace (and '\r').
std::string Trim(std::string_view s);

// Reads a whole file into lines; InputError if it cannot be opened.
std::vector<std::string> ReadLines(const std::string& path);

// Levenshtein distance (insertions, deletions, substitutions; ASCII case-insensitive).
int EditDistance(std::string_view a, std::string_view b);

// The candidate nearest to `word` by EditDistance when it is a plausible typo (at most a third
// of the longer word's letters changed, at least one), else empty. Ties go to the first listed.
std::string ClosestWord(std::string_view word, const std::vector<std::string>& candidates);

// " (did you mean 'x'?)" for the ClosestWord of `word`, or "" when there is none.
std::string DidYouMean(std::string_view word, const std::vector<std::string>& candidates);

}  // namespace rsslam
