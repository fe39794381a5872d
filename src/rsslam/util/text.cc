#include "rsslam/util/text.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>

#include "rsslam/util/error.h"

namespace rsslam {

std::vector<std::string> SplitFields(std::string_view line, bool commas) {
  std::vector<std::string> out;
  std::string cur;
  auto is_sep = [commas](char c) {
    return c == ' ' || c == '\t' || c == '\r' || c == '\n' || (commas && c == ',');
  };
  bool last_was_comma = false;
  for (char c : line) {
    if (is_sep(c)) {
      if (!cur.empty()) {
        out.push_back(cur);
        cur.clear();
      } else if (commas && c == ',' && last_was_comma) {
        out.emplace_back();  // ",," is an empty field, which the caller will reject
      }
      last_was_comma = (c == ',');
    } else {
      cur.push_back(c);
      last_was_comma = false;
    }
  }
  if (!cur.empty()) out.push_back(cur);
  return out;
}

double ParseFiniteDouble(const std::string& field, const std::string& file, int line,
                         const std::string& what) {
  const char* begin = field.c_str();
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(begin, &end);
  if (field.empty() || end == begin || *end != '\0') {
    throw InputError(file, line, "expected a number for " + what + ", found '" + field + "'");
  }
  if (!std::isfinite(v) || errno == ERANGE) {
    throw InputError(file, line, "expected a finite number for " + what + ", found '" + field + "'");
  }
  return v;
}

long long ParseInteger(const std::string& field, const std::string& file, int line,
                       const std::string& what) {
  const char* begin = field.c_str();
  char* end = nullptr;
  errno = 0;
  const long long v = std::strtoll(begin, &end, 10);
  if (field.empty() || end == begin || *end != '\0' || errno == ERANGE) {
    throw InputError(file, line, "expected an integer for " + what + ", found '" + field + "'");
  }
  return v;
}

std::string Trim(std::string_view s) {
  size_t b = 0, e = s.size();
  while (b < e && (s[b] == ' ' || s[b] == '\t' || s[b] == '\r' || s[b] == '\n')) ++b;
  while (e > b && (s[e - 1] == ' ' || s[e - 1] == '\t' || s[e - 1] == '\r' || s[e - 1] == '\n')) --e;
  return std::string(s.substr(b, e - b));
}

std::vector<std::string> ReadLines(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path, 0, "cannot open file for reading");
  std::vector<std::string> lines;
  std::string l;
  while (std::getline(in, l)) lines.push_back(l);
  if (in.bad()) throw InputError(path, 0, "read error");
  return lines;
}

}  // namespace rsslam
