#include "view_json.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <random>

namespace rsslam::app {
namespace {

// Six significant decimals after the point: sub-micrometre at metre scale, short text.
double Round6(double v) { return std::isfinite(v) ? std::round(v * 1e6) / 1e6 : 0.0; }

nlohmann::json Num(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); }

void PutLittleEndian(std::string* out, uint32_t bits, int bytes) {
  for (int i = 0; i < bytes; ++i) out->push_back(static_cast<char>((bits >> (8 * i)) & 0xff));
}

nlohmann::json StatsJson(const eval::ErrorStats& s) {
  return {
      {"n", s.n},          {"rmse", Num(s.rmse)}, {"mean", Num(s.mean)}, {"median", Num(s.median)},
      {"std", Num(s.std)}, {"min", Num(s.min)},   {"max", Num(s.max)}};
}

int StateCode(const std::string& state) {
  if (state == "tracked") return 0;
  if (state == "lost") return 1;
  if (state == "relocalised") return 2;
  if (state == "initialised") return 3;
  if (state == "unreadable") return 4;
  return 5;
}

}  // namespace

std::string Base64(const std::string& bytes) {
  static const char* kDigits = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  for (size_t i = 0; i < bytes.size(); i += 3) {
    uint32_t v = static_cast<unsigned char>(bytes[i]) << 16;
    if (i + 1 < bytes.size()) v |= static_cast<unsigned char>(bytes[i + 1]) << 8;
    if (i + 2 < bytes.size()) v |= static_cast<unsigned char>(bytes[i + 2]);
    out.push_back(kDigits[(v >> 18) & 63]);
    out.push_back(kDigits[(v >> 12) & 63]);
    out.push_back(i + 1 < bytes.size() ? kDigits[(v >> 6) & 63] : '=');
    out.push_back(i + 2 < bytes.size() ? kDigits[v & 63] : '=');
  }
  return out;
}

nlohmann::json PosesJson(const Trajectory& T_w_c, const Sim3& S) {
  nlohmann::json t = nlohmann::json::array(), p = nlohmann::json::array(),
                 q = nlohmann::json::array();
  for (const StampedPose& pose : T_w_c) {
    const Vec3 c = S * pose.T_w_c.translation();
    const Eigen::Quaterniond r = (S.so3() * pose.T_w_c.so3()).quaternion();
    t.push_back(Round6(pose.t));
    for (int k = 0; k < 3; ++k) p.push_back(Round6(c[k]));
    for (double v : {r.x(), r.y(), r.z(), r.w()}) q.push_back(Round6(v));
  }
  return {{"t", t}, {"p", p}, {"q", q}};
}

nlohmann::json PointsJson(const std::vector<PlyPoint>& points, const Sim3& S, int64_t budget,
                          uint64_t seed) {
  std::vector<size_t> order(points.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::mt19937_64 rng(seed);
  std::shuffle(order.begin(), order.end(), rng);
  const size_t n = std::min(order.size(), static_cast<size_t>(std::max<int64_t>(budget, 0)));
  bool has_keyframe = false;
  for (const PlyPoint& p : points) has_keyframe = has_keyframe || p.keyframe >= 0;
  std::string xyz, grey, keyframe;
  xyz.reserve(12 * n);
  for (size_t i = 0; i < n; ++i) {
    const PlyPoint& p = points[order[i]];
    const Vec3 w = S * Vec3(p.x, p.y, p.z);
    for (int k = 0; k < 3; ++k) {
      const float f = static_cast<float>(w[k]);
      uint32_t bits;
      std::memcpy(&bits, &f, 4);
      PutLittleEndian(&xyz, bits, 4);
    }
    const float g = std::round(std::clamp(p.intensity, 0.0f, 255.0f));
    grey.push_back(static_cast<char>(static_cast<uint8_t>(g)));
    // 65535: unknown (or beyond uint16, which only colours would need).
    const uint32_t kf = p.keyframe >= 0 && p.keyframe < 65535 ? p.keyframe : 65535;
    PutLittleEndian(&keyframe, kf, 2);
  }
  return {{"in_file", points.size()},
          {"embedded", n},
          {"xyz", Base64(xyz)},
          {"grey", Base64(grey)},
          {"keyframe", has_keyframe ? nlohmann::json(Base64(keyframe)) : nlohmann::json()}};
}

nlohmann::json FramesJson(const ViewRun& run) {
  const std::vector<int> rows = KeyframeRowOfFrames(run);
  nlohmann::json t = nlohmann::json::array(), state = nlohmann::json::array(),
                 kf = nlohmann::json::array(), good = nlohmann::json::array(),
                 pose = nlohmann::json::array();
  size_t next = 0;  // the trajectory holds the tracked frames in time order
  for (size_t i = 0; i < run.frames.size(); ++i) {
    const ViewFrame& f = run.frames[i];
    while (next < run.trajectory.size() && run.trajectory[next].t < f.t_s - 1e-6) ++next;
    const bool posed =
        next < run.trajectory.size() && std::abs(run.trajectory[next].t - f.t_s) <= 1e-6;
    t.push_back(Round6(f.t_s));
    state.push_back(StateCode(f.state));
    kf.push_back(rows[i]);
    good.push_back(std::round(f.good_fraction * 1e4) / 1e4);
    pose.push_back(posed && f.state != "lost" ? static_cast<int64_t>(next) : -1);
  }
  return {{"t", t}, {"state", state}, {"keyframe", kf}, {"good", good}, {"pose", pose}};
}

nlohmann::json EvalJson(const eval::EvalResult& r) {
  nlohmann::json key = nlohmann::json::array(), err = nlohmann::json::array();
  for (size_t i = 0; i < r.key.size(); ++i) {
    key.push_back(Round6(r.key[i]));
    err.push_back(Round6(r.error_m[i]));
  }
  nlohmann::json j = {
      {"reference", r.ref_name},
      {"pairs", r.pairs},
      {"alignment", eval::AlignmentName(r.alignment)},
      {"scale", r.S_ref_est.scale()},
      {"ate_m", StatsJson(r.ate_m)},
      {"hedborg",
       {{"area_m2", Num(r.hedborg.area_m2)}, {"per_length_m", Num(r.hedborg.per_length_m)}}},
      {"t", key},
      {"error_m", err}};
  if (r.rpe) {
    j["rpe"] = {{"pairs", r.rpe->pairs.size()},
                {"trans_m", StatsJson(r.rpe->trans_m)},
                {"rot_deg", StatsJson(r.rpe->rot_deg)}};
  }
  return j;
}

nlohmann::json CameraJson(const nlohmann::json& summary) {
  if (!summary.is_object() || !summary.contains("options") ||
      !summary["options"].contains("camera"))
    return nullptr;
  return summary["options"]["camera"];
}

Vec3 UpDirection(const std::vector<Trajectory>& aligned) {
  Vec3 down = Vec3::Zero();
  for (const Trajectory& traj : aligned) {
    for (const StampedPose& p : traj) down += p.T_w_c.so3() * Vec3(0, 1, 0);
  }
  if (down.norm() < 1e-9) return Vec3(0, 0, 1);
  return -down.normalized();
}

}  // namespace rsslam::app
