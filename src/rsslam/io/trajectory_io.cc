#include "rsslam/io/trajectory_io.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <sstream>

#include "rsslam/util/error.h"
#include "rsslam/util/text.h"

namespace rsslam {
namespace {

bool IsBlankOrComment(const std::string& line) {
  const std::string t = Trim(line);
  return t.empty() || t[0] == '#';
}

// Quaternion from file values; normalised, zero rejected. Components near 1e154 or larger
// overflow the norm (found by fuzzing: it made the normalised quaternion NaN), so such a
// quaternion is rejected rather than silently turned into garbage.
SO3 ParseQuaternion(double w, double x, double y, double z, const std::string& file, int line) {
  const Eigen::Quaterniond q(w, x, y, z);
  const double norm = q.norm();
  if (!std::isfinite(norm)) {
    throw InputError(file, line,
                     "expected a rotation quaternion, found components too large to normalise");
  }
  if (!(norm > 1e-6)) {
    throw InputError(file, line, "expected a rotation quaternion, found a zero quaternion");
  }
  return SO3(q);
}

// Strictly increasing stamps: duplicated or reordered stamps make association ambiguous.
void CheckIncreasing(double prev, double cur, bool have_prev, const std::string& file, int line,
                     const char* what) {
  if (have_prev && !(cur > prev)) {
    std::ostringstream s;
    s << std::setprecision(17) << "expected " << what << " to increase strictly, found " << cur;
    if (cur == prev) {
      s << " twice (duplicated)";
    } else {
      s << " after " << prev;
    }
    throw InputError(file, line, s.str());
  }
}

// A pose as read, with its stamp as the file writes it (seconds, or EuRoC's integer
// nanoseconds, which a double near 1.4e18 would round) and its line.
template <typename Stamp>
struct ReadPose {
  Stamp stamp;
  int line = 0;
  StampedPose pose;
};

// Individual warnings per kind before they are summed up in one line.
constexpr int kMaxWarningsPerKind = 5;

void AddWarning(TrajectoryFile& result, int& count, int line, const std::string& what) {
  ++count;
  if (count <= kMaxWarningsPerKind) {
    result.warnings.push_back(InputError(result.path, line, what).what());
  }
}

void AddSummary(TrajectoryFile& result, int count, const std::string& what) {
  if (count > kMaxWarningsPerKind) {
    result.warnings.push_back(
        InputError(result.path, 0, std::to_string(count) + " " + what).what());
  }
}

// The header's policy: sort by stamp (stable, so equal stamps keep file order), keep the first
// line of each stamp, one warning per line that was out of order or dropped.
template <typename Stamp>
void OrderByTime(std::vector<ReadPose<Stamp>> read, TrajectoryFile& result) {
  int unsorted = 0, duplicated = 0;
  for (size_t i = 1; i < read.size(); ++i) {
    if (read[i].stamp < read[i - 1].stamp) {
      std::ostringstream s;
      s << std::setprecision(17) << "timestamp " << read[i].stamp << " comes before "
        << read[i - 1].stamp << " (line " << read[i - 1].line
        << "): poses are sorted by time (pairing by time does not depend on line order)";
      AddWarning(result, unsorted, read[i].line, s.str());
    }
  }
  AddSummary(result, unsorted, "lines out of time order, sorted by time");
  std::stable_sort(read.begin(), read.end(),
                   [](const auto& a, const auto& b) { return a.stamp < b.stamp; });
  // Compared as the doubles returned: two EuRoC stamps a few ns apart can round to one.
  int kept_line = 0;
  for (const ReadPose<Stamp>& p : read) {
    if (!result.poses.empty() && p.pose.t == result.poses.back().t) {
      std::ostringstream s;
      s << std::setprecision(17) << "timestamp " << p.stamp << " repeats line " << kept_line
        << ": this line is ignored, the first is kept (as evo pairs them)";
      AddWarning(result, duplicated, p.line, s.str());
      continue;
    }
    kept_line = p.line;
    result.frame_index.push_back(static_cast<long long>(result.poses.size()));
    result.poses.push_back(p.pose);
  }
  AddSummary(result, duplicated, "repeated timestamps, the first line of each kept");
}

std::ofstream OpenForWriting(const std::string& path) {
  std::ofstream out(path);
  if (!out) throw InputError(path, 0, "cannot open file for writing");
  out << std::setprecision(17);
  return out;
}

// A KITTI times file: one time in seconds per line, strictly increasing.
std::vector<double> ReadKittiTimes(const std::string& times_path) {
  std::vector<double> times;
  const std::vector<std::string> lines = ReadLines(times_path);
  for (size_t i = 0; i < lines.size(); ++i) {
    const int line_no = static_cast<int>(i) + 1;
    if (IsBlankOrComment(lines[i])) continue;
    const std::vector<std::string> f = SplitFields(lines[i]);
    if (f.size() != 1) {
      throw InputError(
          times_path, line_no,
          "expected one time in seconds, found " + std::to_string(f.size()) + " fields");
    }
    const double t = ParseFiniteDouble(f[0], times_path, line_no, "time");
    CheckIncreasing(times.empty() ? 0.0 : times.back(), t, !times.empty(), times_path, line_no,
                    "times");
    times.push_back(t);
  }
  return times;
}

// A frame index written as "12" or "12.0" by different tools.
long long ParseKittiFrameIndex(const std::string& field, const std::string& path, int line_no) {
  const double d = ParseFiniteDouble(field, path, line_no, "frame index");
  // Above 2^53 a double no longer holds every integer (and above ~9.2e18 the cast to
  // long long is undefined, found by fuzzing).
  if (d < 0 || d != std::floor(d) || d > 9007199254740992.0) {
    throw InputError(path, line_no,
                     "expected a non-negative integer frame index, found '" + field + "'");
  }
  return static_cast<long long>(d);
}

// The 3x4 row-major pose starting at field `off`, its 3x3 block checked to be a rotation.
SE3 ParseKittiPose(const std::vector<std::string>& f, size_t off, const std::string& path,
                   int line_no) {
  Eigen::Matrix<double, 3, 4> m;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 4; ++c) {
      m(r, c) =
          ParseFiniteDouble(f[off + 4 * r + c], path, line_no,
                            "pose entry (" + std::to_string(r) + "," + std::to_string(c) + ")");
    }
  }
  const Mat3 R = m.block<3, 3>(0, 0);
  // Files store 6-9 digits; anything further from a rotation is not a pose.
  if ((R.transpose() * R - Mat3::Identity()).cwiseAbs().maxCoeff() > 1e-3 || R.determinant() < 0) {
    throw InputError(path, line_no, "expected a rotation matrix in the 3x3 block");
  }
  return SE3::FromMatrix(m);
}

}  // namespace

TrajectoryFile ReadTumTrajectory(const std::string& path) {
  TrajectoryFile result;
  result.path = path;
  const std::vector<std::string> lines = ReadLines(path);
  std::vector<ReadPose<double>> read;
  for (size_t i = 0; i < lines.size(); ++i) {
    const int line_no = static_cast<int>(i) + 1;
    if (IsBlankOrComment(lines[i])) continue;
    const std::vector<std::string> f = SplitFields(lines[i]);
    if (f.size() != 8) {
      throw InputError(
          path, line_no,
          "expected 8 fields 't tx ty tz qx qy qz qw', found " + std::to_string(f.size()));
    }
    static const char* kNames[8] = {"t", "tx", "ty", "tz", "qx", "qy", "qz", "qw"};
    double v[8];
    for (int k = 0; k < 8; ++k) v[k] = ParseFiniteDouble(f[k], path, line_no, kNames[k]);
    ReadPose<double> p{v[0], line_no, {}};
    p.pose.t = v[0];
    p.pose.T_w_c =
        SE3(ParseQuaternion(v[7], v[4], v[5], v[6], path, line_no), Vec3(v[1], v[2], v[3]));
    read.push_back(p);
  }
  if (read.empty()) throw InputError(path, 0, "expected at least one pose, found none");
  OrderByTime(std::move(read), result);
  return result;
}

void WriteTumTrajectory(const std::string& path, const Trajectory& poses) {
  std::ofstream out = OpenForWriting(path);
  out << "# timestamp tx ty tz qx qy qz qw\n";
  for (const StampedPose& p : poses) {
    const Vec3& t = p.T_w_c.translation();
    const Eigen::Quaterniond& q = p.T_w_c.so3().quaternion();
    out << p.t << ' ' << t.x() << ' ' << t.y() << ' ' << t.z() << ' ' << q.x() << ' ' << q.y()
        << ' ' << q.z() << ' ' << q.w() << '\n';
  }
  if (!out) throw InputError(path, 0, "write failed");
}

TrajectoryFile ReadKittiPoses(const std::string& poses_path, const std::string& times_path) {
  TrajectoryFile result;
  result.path = poses_path;
  result.has_times = !times_path.empty();
  const std::vector<double> times =
      result.has_times ? ReadKittiTimes(times_path) : std::vector<double>{};
  const std::vector<std::string> lines = ReadLines(poses_path);
  int data_lines = 0;
  bool indexed = false;
  for (size_t i = 0; i < lines.size(); ++i) {
    const int line_no = static_cast<int>(i) + 1;
    if (IsBlankOrComment(lines[i])) continue;
    const std::vector<std::string> f = SplitFields(lines[i]);
    if (f.size() != 12 && f.size() != 13) {
      throw InputError(poses_path, line_no,
                       "expected 12 numbers (3x4 row-major pose) or 13 (frame index + pose), "
                       "found " +
                           std::to_string(f.size()));
    }
    const size_t off = f.size() - 12;
    long long index = data_lines;
    if (off == 1) {
      index = ParseKittiFrameIndex(f[0], poses_path, line_no);
      indexed = true;
    }
    ++data_lines;
    if (!result.frame_index.empty() && index <= result.frame_index.back()) {
      throw InputError(poses_path, line_no,
                       "expected frame indices to increase strictly, found " +
                           std::to_string(index) + " after " +
                           std::to_string(result.frame_index.back()));
    }
    StampedPose p;
    p.T_w_c = ParseKittiPose(f, off, poses_path, line_no);
    if (result.has_times) {
      if (index >= static_cast<long long>(times.size())) {
        throw InputError(poses_path, line_no,
                         "frame " + std::to_string(index) + " has no time in " + times_path + " (" +
                             std::to_string(times.size()) + " times)");
      }
      p.t = times[index];
    } else {
      p.t = static_cast<double>(index);
    }
    result.frame_index.push_back(index);
    result.poses.push_back(p);
  }
  if (result.poses.empty())
    throw InputError(poses_path, 0, "expected at least one pose, found none");
  if (result.has_times && !indexed && times.size() != result.poses.size()) {
    throw InputError(times_path, 0,
                     "expected one time per pose of " + poses_path + " (" +
                         std::to_string(result.poses.size()) + "), found " +
                         std::to_string(times.size()));
  }
  return result;
}

void WriteKittiPoses(const std::string& path, const Trajectory& poses) {
  std::ofstream out = OpenForWriting(path);
  for (const StampedPose& p : poses) {
    const Eigen::Matrix4d m = p.T_w_c.matrix();
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 4; ++c) out << (r || c ? " " : "") << m(r, c);
    }
    out << '\n';
  }
  if (!out) throw InputError(path, 0, "write failed");
}

TrajectoryFile ReadEurocGroundTruth(const std::string& csv_path, const SE3& T_b_c) {
  TrajectoryFile result;
  result.path = csv_path;
  const std::vector<std::string> lines = ReadLines(csv_path);
  std::vector<ReadPose<long long>> read;
  for (size_t i = 0; i < lines.size(); ++i) {
    const int line_no = static_cast<int>(i) + 1;
    if (IsBlankOrComment(lines[i])) continue;
    const std::vector<std::string> f = SplitFields(lines[i], /*commas=*/true);
    if (f.size() < 8) {
      throw InputError(
          csv_path, line_no,
          "expected at least 8 fields 'timestamp [ns], p_RS_R xyz, q_RS wxyz', found " +
              std::to_string(f.size()));
    }
    const long long ns = ParseInteger(f[0], csv_path, line_no, "timestamp [ns]");
    static const char* kNames[7] = {"p_RS_R_x", "p_RS_R_y", "p_RS_R_z", "q_RS_w",
                                    "q_RS_x",   "q_RS_y",   "q_RS_z"};
    double v[7];
    for (int k = 0; k < 7; ++k) v[k] = ParseFiniteDouble(f[k + 1], csv_path, line_no, kNames[k]);
    const SE3 T_w_b(ParseQuaternion(v[3], v[4], v[5], v[6], csv_path, line_no),
                    Vec3(v[0], v[1], v[2]));
    ReadPose<long long> p{ns, line_no, {}};
    // Whole seconds and the remainder separately: ns / 1e9 in one step loses ~100 ns.
    p.pose.t =
        static_cast<double>(ns / 1000000000LL) + static_cast<double>(ns % 1000000000LL) * 1e-9;
    p.pose.T_w_c = T_w_b * T_b_c;
    read.push_back(p);
  }
  if (read.empty()) throw InputError(csv_path, 0, "expected at least one pose, found none");
  OrderByTime(std::move(read), result);
  return result;
}

TrajectoryFormat ParseTrajectoryFormat(const std::string& name) {
  if (name == "tum") return TrajectoryFormat::kTum;
  if (name == "kitti") return TrajectoryFormat::kKitti;
  if (name == "euroc") return TrajectoryFormat::kEuroc;
  throw InputError("", 0, "expected trajectory format tum, kitti or euroc, found '" + name + "'");
}

TrajectoryFormat GuessTrajectoryFormat(const std::string& path) {
  if (path.size() >= 4 && path.compare(path.size() - 4, 4, ".csv") == 0) {
    return TrajectoryFormat::kEuroc;
  }
  const std::vector<std::string> lines = ReadLines(path);
  for (size_t i = 0; i < lines.size(); ++i) {
    if (IsBlankOrComment(lines[i])) continue;
    const size_t n = SplitFields(lines[i]).size();
    if (n == 8) return TrajectoryFormat::kTum;
    if (n == 12 || n == 13) return TrajectoryFormat::kKitti;
    throw InputError(path, static_cast<int>(i) + 1,
                     "cannot tell the trajectory format: expected 8 fields (TUM) or 12/13 (KITTI), "
                     "found " +
                         std::to_string(n) + "; give the format explicitly");
  }
  throw InputError(path, 0, "expected at least one pose, found none");
}

TrajectoryFile ReadTrajectoryFile(const std::string& path, TrajectoryFormat format,
                                  const std::string& times_path, const SE3& T_b_c) {
  switch (format) {
    case TrajectoryFormat::kTum:
      return ReadTumTrajectory(path);
    case TrajectoryFormat::kKitti:
      return ReadKittiPoses(path, times_path);
    case TrajectoryFormat::kEuroc:
      return ReadEurocGroundTruth(path, T_b_c);
  }
  throw InternalError("unknown trajectory format");
}

}  // namespace rsslam
