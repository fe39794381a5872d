#include "rsslam/io/dataset_lists.h"

#include <iomanip>
#include <sstream>
#include <unordered_map>

#include "rsslam/util/error.h"
#include "rsslam/util/text.h"

namespace rsslam {
namespace {

// Calls `fn(line_number, fields)` for every non-blank, non-comment line.
template <typename Fn>
void ForEachDataLine(std::istream& in, const std::string& file, bool commas, Fn&& fn) {
  std::string line;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    const std::string trimmed = Trim(line);
    if (trimmed.empty() || trimmed[0] == '#') continue;
    fn(number, SplitFields(trimmed, commas));
  }
  if (in.bad()) throw InputError(file, number, "read error");
}

std::string FormatSeconds(double t) {
  std::ostringstream s;
  s << std::setprecision(17) << t;
  return s.str();
}

// Timestamps must strictly increase: a duplicate or a step back means a broken or merged listing,
// and every later stage (interpolation, association) assumes increasing time.
template <typename T>
void CheckIncreasing(const T& previous, const T& current, int previous_line, int line,
                     const std::string& file, const std::string& unit) {
  if (current > previous) return;
  std::ostringstream s;
  s << std::setprecision(17) << "expected a timestamp after " << previous << ' ' << unit
    << " (line " << previous_line << "), found " << current << ' ' << unit
    << (current == previous ? " (duplicated timestamp)" : " (timestamps go back)");
  throw InputError(file, line, s.str());
}

void CheckNonNegative(double t, const std::string& file, int line) {
  if (t < 0)
    throw InputError(file, line, "expected a non-negative timestamp, found " + FormatSeconds(t));
}

// Rejects an image listed twice (two lines would yield the same frame at two times).
class DuplicateNames {
 public:
  DuplicateNames(std::string file, std::string what)
      : file_(std::move(file)), what_(std::move(what)) {}
  void Add(const std::string& name, int line) {
    auto [it, inserted] = first_line_.emplace(name, line);
    if (!inserted) {
      throw InputError(
          file_, line,
          what_ + " '" + name + "' is already listed at line " + std::to_string(it->second));
    }
  }

 private:
  std::string file_, what_;
  std::unordered_map<std::string, int> first_line_;
};

}  // namespace

std::vector<TimesTxtEntry> ParseTimesTxt(std::istream& in, const std::string& file) {
  std::vector<TimesTxtEntry> out;
  size_t columns = 0;
  int columns_line = 0;
  DuplicateNames names(file, "image");
  ForEachDataLine(in, file, /*commas=*/false, [&](int line, const std::vector<std::string>& f) {
    if (f.empty() || f.size() > 3) {
      throw InputError(file, line,
                       "expected 'timestamp', 'name timestamp' or 'name timestamp exposure_ms', "
                       "found " +
                           std::to_string(f.size()) + " fields");
    }
    if (columns == 0) {
      columns = f.size();
      columns_line = line;
    } else if (f.size() != columns) {
      throw InputError(file, line,
                       "expected " + std::to_string(columns) + " fields as on line " +
                           std::to_string(columns_line) + ", found " + std::to_string(f.size()));
    }
    TimesTxtEntry e;
    e.line = line;
    const size_t t_field = columns == 1 ? 0 : 1;
    if (columns > 1) {
      e.id = f[0];
      names.Add(e.id, line);
    }
    e.t_s = ParseFiniteDouble(f[t_field], file, line, "the timestamp (seconds)");
    CheckNonNegative(e.t_s, file, line);
    if (columns == 3) {
      e.exposure_ms = ParseFiniteDouble(f[2], file, line, "the exposure time (ms)");
      if (e.exposure_ms < 0) {
        throw InputError(file, line, "expected a non-negative exposure time, found " + f[2]);
      }
    }
    if (!out.empty()) CheckIncreasing(out.back().t_s, e.t_s, out.back().line, line, file, "s");
    out.push_back(std::move(e));
  });
  return out;
}

std::vector<RgbTxtEntry> ParseRgbTxt(std::istream& in, const std::string& file) {
  std::vector<RgbTxtEntry> out;
  DuplicateNames names(file, "image");
  ForEachDataLine(in, file, /*commas=*/false, [&](int line, const std::vector<std::string>& f) {
    if (f.size() != 2) {
      throw InputError(
          file, line,
          "expected 'timestamp filename', found " + std::to_string(f.size()) + " fields");
    }
    RgbTxtEntry e;
    e.line = line;
    e.t_s = ParseFiniteDouble(f[0], file, line, "the timestamp (seconds)");
    CheckNonNegative(e.t_s, file, line);
    e.relative_path = f[1];
    names.Add(e.relative_path, line);
    if (!out.empty()) CheckIncreasing(out.back().t_s, e.t_s, out.back().line, line, file, "s");
    out.push_back(std::move(e));
  });
  return out;
}

std::vector<AslCsvEntry> ParseAslCameraCsv(std::istream& in, const std::string& file) {
  std::vector<AslCsvEntry> out;
  DuplicateNames names(file, "image");
  ForEachDataLine(in, file, /*commas=*/true, [&](int line, const std::vector<std::string>& f) {
    if (f.size() != 2 || f[0].empty() || f[1].empty()) {
      throw InputError(
          file, line,
          "expected 'timestamp_ns,filename', found " + std::to_string(f.size()) + " fields");
    }
    AslCsvEntry e;
    e.line = line;
    e.t_ns = ParseInteger(f[0], file, line, "the timestamp (integer nanoseconds)");
    if (e.t_ns < 0) {
      throw InputError(file, line, "expected a non-negative timestamp, found " + f[0] + " ns");
    }
    e.t_s = static_cast<double>(e.t_ns) * 1e-9;
    e.filename = f[1];
    names.Add(e.filename, line);
    if (!out.empty()) CheckIncreasing(out.back().t_ns, e.t_ns, out.back().line, line, file, "ns");
    out.push_back(std::move(e));
  });
  return out;
}

}  // namespace rsslam
