// Parsers for the per-frame listing files of image datasets: TUM monoVO / simulator `times.txt`,
// TUM RGB-D `rgb.txt` and ASL (EuRoC, TUM RS-VI) `mav0/camN/data.csv`.
//
// They parse from a stream so they can be fuzzed and tested without files; `file` is only the name
// used in error messages. Each returns one entry per data line, keeping the 1-based line number so
// later checks (a listed image that does not exist) can still name the line. Every parser rejects,
// with InputError "file:line: what was expected":
//   - a wrong number of fields, a field that is not a number where one is expected,
//   - NaN / inf / negative timestamps,
//   - timestamps that do not strictly increase (duplicates included),
//   - the same image listed twice.
// Blank lines and lines starting with '#' are skipped everywhere (the ASL header is such a line).
#pragma once

#include <cstdint>
#include <istream>
#include <string>
#include <vector>

namespace rsslam {

// One line of a `times.txt`. Three layouts are accepted, and every line of a file must use the
// same one:
//   "timestamp"                       -> the i-th line belongs to the i-th image sorted by name;
//   "name_or_index timestamp"         -> the simulator's "index timestamp";
//   "name_or_index timestamp exposure_ms" -> TUM monoVO ("00000 1.234 10.0").
struct TimesTxtEntry {
  int line = 0;               // 1-based line in the file
  std::string id;             // image name (file stem) or index; empty in the one-column layout
  double t_s = 0.0;           // first-row exposure time, seconds
  double exposure_ms = -1.0;  // -1 when the file has no exposure column
};
std::vector<TimesTxtEntry> ParseTimesTxt(std::istream& in, const std::string& file);

// One line of a TUM RGB-D `rgb.txt`: "timestamp filename", filename relative to the dataset root.
struct RgbTxtEntry {
  int line = 0;
  double t_s = 0.0;
  std::string relative_path;
};
std::vector<RgbTxtEntry> ParseRgbTxt(std::istream& in, const std::string& file);

// One line of an ASL camera `data.csv`: "timestamp_ns,filename", filename relative to `data/`.
struct AslCsvEntry {
  int line = 0;
  int64_t t_ns = 0;
  double t_s = 0.0;  // t_ns * 1e-9
  std::string filename;
};
std::vector<AslCsvEntry> ParseAslCameraCsv(std::istream& in, const std::string& file);

}  // namespace rsslam
