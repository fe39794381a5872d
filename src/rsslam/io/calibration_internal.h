// Shared pieces of the calibration parsers (not part of the io API).
#pragma once

#include <yaml-cpp/yaml.h>

#include <initializer_list>
#include <string>
#include <vector>

#include "rsslam/io/calibration.h"

namespace rsslam::calibration_internal {

// Checks the spec (InputError at `line` naming the problem) and builds the Calibration with
// the kKeepK output.
Calibration Finish(const std::string& path, CalibrationFormat format, const CameraModelSpec& spec,
                   int line);

Calibration ParseCameraTxt(const std::string& path, const std::vector<std::string>& lines);

// "unknown <what> '<word>'[ in <where>] (did you mean '<closest>'?; expected a, b, c)": the one
// message every reader gives for a key or keyword it does not know (the suggestion only for a
// plausible typo, util/text.h ClosestWord).
std::string UnknownWord(const std::string& what, const std::string& word,
                        const std::vector<std::string>& expected, const std::string& where = "");

// Typed access to a YAML document with "file:line: what was expected" errors. Lines are 1-based
// (yaml-cpp marks are 0-based); a node without a mark reports the line of its parent.
class YamlReader {
 public:
  explicit YamlReader(std::string path) : path_(std::move(path)) {}
  const std::string& path() const { return path_; }

  int Line(const YAML::Node& node, int fallback = 1) const;
  [[noreturn]] void Fail(int line, const std::string& what) const;

  bool Has(const YAML::Node& map, const std::string& key) const;
  // The value of a required key; `parent_line` is reported when it is missing. An empty value
  // ("key:") is an error unless `allow_empty`.
  YAML::Node Get(const YAML::Node& map, const std::string& key, int parent_line,
                 bool allow_empty = false) const;
  // The line of `key:` in `map` (`fallback` when absent).
  int KeyLine(const YAML::Node& map, const std::string& key, int fallback) const;
  // InputError at the first key not in `allowed` (UnknownWord: the line, a suggestion and the
  // expected keys), so that no reader silently drops a misspelled key.
  void OnlyKeys(const YAML::Node& map, const std::vector<std::string>& allowed,
                const std::string& where) const;

  double Number(const YAML::Node& node, const std::string& what) const;
  long long Integer(const YAML::Node& node, const std::string& what) const;
  std::string String(const YAML::Node& node, const std::string& what) const;
  // A flow or block sequence of numbers (an empty `key:` is an empty list).
  std::vector<double> Numbers(const YAML::Node& node, const std::string& what) const;
  // A sequence of exactly `count` numbers.
  std::vector<double> Numbers(const YAML::Node& node, const std::string& what, size_t count) const;
  // [width, height], both in [1, 100000].
  std::pair<int, int> Resolution(const YAML::Node& node, const std::string& what) const;

 private:
  std::string path_;
};

// A rigid transform from 16 row-major numbers: the last row must be 0 0 0 1 and the rotation
// orthonormal to 1e-4 (calibration files print ~9 digits); InputError at `line` otherwise.
SE3 RigidFromRowMajor(const YamlReader& y, const std::vector<double>& m, int line,
                      const std::string& what);

// The optional `rolling_shutter:` block of `root` (the project's YAML, and the optional node of
// the OpenCV and EuRoC formats) into c->rolling_shutter and c->frame_rate_hz:
//   rolling_shutter:
//     readout_time_s: 0.030        # whole-frame readout t_r
//     inter_frame_delay_s: 0.0033  # optional t_d; or frame_rate_hz: 30
//     row_order: top_to_bottom     # optional; or bottom_to_top
// t_r, t_d and the frame rate f are related by 1/f = t_r + t_d (eq. 2.6): given f, t_d is
// 1/f − t_r; given t_d, f is 1/(t_r + t_d); given both, they must agree to 1 µs. A rate the
// format already gave (`c->frame_rate_hz`, e.g. EuRoC's rate_hz) counts as a given f: a
// frame_rate_hz in the block must agree with it. Nothing changes when the block is absent.
void ParseRollingShutterBlock(const YamlReader& y, const YAML::Node& root, Calibration* c);

Calibration ParseProjectYaml(const YamlReader& y, const YAML::Node& root);
Calibration ParseKalibrYaml(const YamlReader& y, const YAML::Node& root);
Calibration ParseOpenCvYaml(const YamlReader& y, const YAML::Node& root);
Calibration ParseEurocYaml(const YamlReader& y, const YAML::Node& root);

}  // namespace rsslam::calibration_internal
