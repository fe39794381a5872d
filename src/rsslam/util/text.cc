#include "rsslam/util/text.h"

#include <algorithm>
#include <cctype>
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
    throw InputError(file, line,
                     "expected a finite number for " + what + ", found '" + field + "'");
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
  while (e > b && (s[e - 1] == ' ' || s[e - 1] == '\t' || s[e - 1] == '\r' || s[e - 1] == '\n'))
    --e;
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

int EditDistance(std::string_view a, std::string_view b) {
  // Optimal string alignment: Levenshtein plus the swap of two neighbours ("widht"), the
  // commonest typo, counted as one edit. d[i][j] = distance of a[0, i) and b[0, j).
  const auto same = [&](size_t i, size_t j) {
    return std::tolower(static_cast<unsigned char>(a[i])) ==
           std::tolower(static_cast<unsigned char>(b[j]));
  };
  const size_t w = b.size() + 1;
  std::vector<int> d((a.size() + 1) * w);
  for (size_t i = 0; i <= a.size(); ++i) d[i * w] = static_cast<int>(i);
  for (size_t j = 0; j <= b.size(); ++j) d[j] = static_cast<int>(j);
  for (size_t i = 1; i <= a.size(); ++i) {
    for (size_t j = 1; j <= b.size(); ++j) {
      int v = std::min({d[(i - 1) * w + j] + 1, d[i * w + j - 1] + 1,
                        d[(i - 1) * w + j - 1] + (same(i - 1, j - 1) ? 0 : 1)});
      if (i > 1 && j > 1 && same(i - 1, j - 2) && same(i - 2, j - 1))
        v = std::min(v, d[(i - 2) * w + j - 2] + 1);
      d[i * w + j] = v;
    }
  }
  return d.back();
}

std::string ClosestWord(std::string_view word, const std::vector<std::string>& candidates) {
  std::string best;
  int best_distance = 0;
  for (const std::string& c : candidates) {
    const int d = EditDistance(word, c);
    const int limit = std::max<int>(1, static_cast<int>(std::max(word.size(), c.size())) / 3);
    if (d <= limit && (best.empty() || d < best_distance)) {
      best = c;
      best_distance = d;
    }
  }
  return best;
}

std::string DidYouMean(std::string_view word, const std::vector<std::string>& candidates) {
  const std::string closest = ClosestWord(word, candidates);
  return closest.empty() ? "" : " (did you mean '" + closest + "'?)";
}

}  // namespace rsslam
