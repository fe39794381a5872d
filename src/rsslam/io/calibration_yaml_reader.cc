#include <algorithm>

#include "rsslam/io/calibration_internal.h"
#include "rsslam/util/error.h"
#include "rsslam/util/text.h"

namespace rsslam::calibration_internal {

int YamlReader::Line(const YAML::Node& node, int fallback) const {
  if (!node.IsDefined()) return fallback;
  const YAML::Mark m = node.Mark();
  return m.is_null() ? fallback : m.line + 1;
}

void YamlReader::Fail(int line, const std::string& what) const {
  throw InputError(path_, line, what);
}

bool YamlReader::Has(const YAML::Node& map, const std::string& key) const {
  if (!map.IsMap()) return false;
  for (const auto& kv : map) {
    if (kv.first.IsScalar() && kv.first.Scalar() == key) return true;
  }
  return false;
}

YAML::Node YamlReader::Get(const YAML::Node& map, const std::string& key, int parent_line,
                           bool allow_empty) const {
  if (!map.IsMap()) Fail(Line(map, parent_line), "expected a mapping containing '" + key + ":'");
  for (const auto& kv : map) {
    if (kv.first.IsScalar() && kv.first.Scalar() == key) {
      // An empty value's mark points past its key, so report the key's line.
      if (kv.second.IsNull() && !allow_empty)
        Fail(Line(kv.first), "expected a value for '" + key + ":'");
      return kv.second;
    }
  }
  Fail(parent_line, "missing key '" + key + ":'");
}

int YamlReader::KeyLine(const YAML::Node& map, const std::string& key, int fallback) const {
  if (!map.IsMap()) return fallback;
  for (const auto& kv : map) {
    if (kv.first.IsScalar() && kv.first.Scalar() == key) return Line(kv.first, fallback);
  }
  return fallback;
}

void YamlReader::OnlyKeys(const YAML::Node& map, std::initializer_list<const char*> allowed,
                          const std::string& where) const {
  for (const auto& kv : map) {
    const std::string key = kv.first.Scalar();
    if (std::none_of(allowed.begin(), allowed.end(), [&](const char* a) { return key == a; })) {
      std::string list;
      for (const char* a : allowed) list += std::string(list.empty() ? "" : ", ") + a;
      Fail(Line(kv.first), "unknown key '" + key + "' in " + where + " (expected " + list + ")");
    }
  }
}

double YamlReader::Number(const YAML::Node& node, const std::string& what) const {
  if (!node.IsScalar()) Fail(Line(node), "expected a number for " + what);
  return ParseFiniteDouble(Trim(node.Scalar()), path_, Line(node), what);
}

long long YamlReader::Integer(const YAML::Node& node, const std::string& what) const {
  if (!node.IsScalar()) Fail(Line(node), "expected an integer for " + what);
  return ParseInteger(Trim(node.Scalar()), path_, Line(node), what);
}

std::string YamlReader::String(const YAML::Node& node, const std::string& what) const {
  if (!node.IsScalar()) Fail(Line(node), "expected a word for " + what);
  return Trim(node.Scalar());
}

std::vector<double> YamlReader::Numbers(const YAML::Node& node, const std::string& what) const {
  if (node.IsNull()) return {};
  if (!node.IsSequence()) Fail(Line(node), "expected a list of numbers [a, b, ...] for " + what);
  std::vector<double> out;
  for (const auto& item : node) {
    out.push_back(Number(item, what + " element " + std::to_string(out.size() + 1)));
  }
  return out;
}

std::vector<double> YamlReader::Numbers(const YAML::Node& node, const std::string& what,
                                        size_t count) const {
  const std::vector<double> v = Numbers(node, what);
  if (v.size() != count) {
    Fail(Line(node), "expected " + std::to_string(count) + " numbers for " + what + ", found " +
                         std::to_string(v.size()));
  }
  return v;
}

std::pair<int, int> YamlReader::Resolution(const YAML::Node& node, const std::string& what) const {
  if (!node.IsSequence() || node.size() != 2) {
    Fail(Line(node), "expected [width, height] for " + what);
  }
  const long long w = Integer(node[0], what + " width");
  const long long h = Integer(node[1], what + " height");
  if (w < 1 || h < 1 || w > 100000 || h > 100000) {
    Fail(Line(node), "expected " + what + " in [1, 100000] pixels");
  }
  return {static_cast<int>(w), static_cast<int>(h)};
}

}  // namespace rsslam::calibration_internal

namespace rsslam::calibration_internal {

SE3 RigidFromRowMajor(const YamlReader& y, const std::vector<double>& m, int line,
                      const std::string& what) {
  RSSLAM_CHECK(m.size() == 16);
  Eigen::Matrix4d t;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) t(r, c) = m[4 * r + c];
  if (t(3, 0) != 0 || t(3, 1) != 0 || t(3, 2) != 0 || t(3, 3) != 1) {
    y.Fail(line, "expected the last row of " + what + " to be 0 0 0 1");
  }
  const Eigen::Matrix3d r = t.block<3, 3>(0, 0);
  if ((r.transpose() * r - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() > 1e-4 ||
      r.determinant() < 0) {
    y.Fail(line, "expected a rotation (orthonormal, determinant +1) in " + what);
  }
  return SE3::FromMatrix(t);
}

}  // namespace rsslam::calibration_internal
