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

}  // namespace rsslam
