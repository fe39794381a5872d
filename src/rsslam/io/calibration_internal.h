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
  // InputError at the first key not in `allowed`.
  void OnlyKeys(const YAML::Node& map, std::initializer_list<const char*> allowed,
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

Calibration ParseProjectYaml(const YamlReader& y, const YAML::Node& root);
Calibration ParseKalibrYaml(const YamlReader& y, const YAML::Node& root);
Calibration ParseOpenCvYaml(const YamlReader& y, const YAML::Node& root);
Calibration ParseEurocYaml(const YamlReader& y, const YAML::Node& root);

}  // namespace rsslam::calibration_internal
