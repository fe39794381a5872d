#include <algorithm>
#include <cmath>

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

std::string UnknownWord(const std::string& what, const std::string& word,
                        const std::vector<std::string>& expected, const std::string& where) {
  std::string list;
  for (const std::string& e : expected) list += (list.empty() ? "" : ", ") + e;
  const std::string closest = ClosestWord(word, expected);
  return "unknown " + what + " '" + word + "'" + (where.empty() ? "" : " in " + where) + " (" +
         (closest.empty() ? "" : "did you mean '" + closest + "'?; ") + "expected " + list + ")";
}

void YamlReader::OnlyKeys(const YAML::Node& map, const std::vector<std::string>& allowed,
                          const std::string& where) const {
  if (!map.IsMap()) return;
  for (const auto& kv : map) {
    const std::string key = kv.first.IsScalar() ? kv.first.Scalar() : "(not a word)";
    if (std::find(allowed.begin(), allowed.end(), key) == allowed.end())
      Fail(Line(kv.first), UnknownWord("key", key, allowed, where));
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

namespace rsslam::calibration_internal {
namespace {

// 1/f = t_r + t_d (eq. 2.6) from what the block and the format gave; `f` may come from either.
void SetFrameTiming(const YamlReader& y, int tr_line, int f_line, double t_r,
                    std::optional<double> t_d, std::optional<double> f, Calibration* c) {
  if (f) {
    if (t_r > 1.0 / *f * (1.0 + 1e-9)) {
      y.Fail(tr_line, "readout_time_s is longer than the frame interval 1/frame_rate_hz (" +
                          std::to_string(1000.0 / *f) + " ms)");
    }
    if (t_d && std::abs(t_r + *t_d - 1.0 / *f) > 1e-6) {
      y.Fail(f_line,
             "frame_rate_hz disagrees with readout_time_s + inter_frame_delay_s "
             "(1/f = t_r + t_d, eq. 2.6)");
    }
    c->frame_rate_hz = *f;
    c->rolling_shutter.inter_frame_delay_s = t_d ? *t_d : std::max(0.0, 1.0 / *f - t_r);
  } else if (t_d) {
    c->rolling_shutter.inter_frame_delay_s = *t_d;
    if (t_r + *t_d > 0.0) {
      // The rate this implies must be one frame_rate_hz: would accept, or the file written back
      // by WriteProjectCalibration (which states the rate) would not load (found by fuzzing).
      const double implied = 1.0 / (t_r + *t_d);
      if (!(implied < 1e5)) {
        y.Fail(tr_line,
               "readout_time_s + inter_frame_delay_s must be at least 10 us (a frame rate below "
               "1e5 Hz)");
      }
      c->frame_rate_hz = implied;
    }
  }
}

}  // namespace

void ParseRollingShutterBlock(const YamlReader& y, const YAML::Node& root, Calibration* c) {
  if (!y.Has(root, "rolling_shutter")) return;
  const YAML::Node rs = y.Get(root, "rolling_shutter", y.Line(root));
  const int rs_line = y.KeyLine(root, "rolling_shutter", y.Line(rs));
  if (!rs.IsMap()) y.Fail(rs_line, "expected rolling_shutter: to be a mapping");
  y.OnlyKeys(rs, {"readout_time_s", "inter_frame_delay_s", "frame_rate_hz", "row_order"},
             "rolling_shutter");
  const YAML::Node tr_node = y.Get(rs, "readout_time_s", rs_line);
  const double t_r = y.Number(tr_node, "readout_time_s");
  if (t_r < 0.0) y.Fail(y.Line(tr_node), "expected readout_time_s >= 0");
  c->rolling_shutter.readout_s = t_r;
  std::optional<double> t_d;
  if (y.Has(rs, "inter_frame_delay_s")) {
    const YAML::Node n = y.Get(rs, "inter_frame_delay_s", rs_line);
    t_d = y.Number(n, "inter_frame_delay_s");
    if (*t_d < 0.0) y.Fail(y.Line(n), "expected inter_frame_delay_s >= 0");
  }
  std::optional<double> f = c->frame_rate_hz;
  int f_line = rs_line;
  if (y.Has(rs, "frame_rate_hz")) {
    const YAML::Node n = y.Get(rs, "frame_rate_hz", rs_line);
    const double block_f = y.Number(n, "frame_rate_hz");
    f_line = y.Line(n);
    if (!(block_f > 0.0 && block_f < 1e5)) y.Fail(f_line, "expected frame_rate_hz in (0, 1e5)");
    if (f && std::abs(1.0 / block_f - 1.0 / *f) > 1e-6) {
      y.Fail(f_line,
             "frame_rate_hz disagrees with the file's frame rate (" + std::to_string(*f) + " Hz)");
    }
    f = block_f;
  }
  SetFrameTiming(y, y.Line(tr_node), f_line, t_r, t_d, f, c);
  if (y.Has(rs, "row_order")) {
    const YAML::Node n = y.Get(rs, "row_order", rs_line);
    const std::string order = y.String(n, "row_order");
    if (order == "top_to_bottom") {
      c->rolling_shutter.row_order = RowOrder::kTopToBottom;
    } else if (order == "bottom_to_top") {
      c->rolling_shutter.row_order = RowOrder::kBottomToTop;
    } else {
      y.Fail(y.Line(n), UnknownWord("row_order", order, {"top_to_bottom", "bottom_to_top"}));
    }
  }
  const std::string problem =
      c->rolling_shutter.Problem(c->frame_rate_hz ? 1.0 / *c->frame_rate_hz : 0.0);
  if (!problem.empty()) y.Fail(y.Line(tr_node), "invalid rolling_shutter: " + problem);
}

}  // namespace rsslam::calibration_internal
