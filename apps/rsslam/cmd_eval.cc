// `rsslam eval`: compare estimated trajectories with a reference (thesis §3.2; ATE / RPE as evo
// and the TUM benchmark scripts compute them). One table row per estimate; --json writes every
// figure, --plot an SVG of the aligned trajectories and the error over time.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>

#include "body_to_cam.h"
#include "commands.h"
#include "rsslam/eval/evaluate.h"
#include "rsslam/eval/plot_svg.h"
#include "rsslam/io/trajectory_io.h"
#include "rsslam/util/error.h"
#include "rsslam/util/text.h"

namespace rsslam::app {
namespace {

struct EvalArgs {
  std::string gt;
  std::vector<std::string> est;
  std::string align = "sim3";
  std::string assoc = "auto";
  std::string interp = "none";
  double max_dt_s = 0.02;
  double offset_s = 0.0;
  double delta = 1.0;
  std::string delta_unit = "auto";
  bool no_rpe = false;
  std::string format = "auto";
  std::string gt_times;
  std::vector<std::string> est_times;
  std::vector<std::string> labels;
  std::string body_to_cam;
  std::string json_path;
  std::string plot_path;
};

// Row labels that tell the estimates apart: --label when given, else the file name, with as
// many parent folders as it takes to make it unique ("off/trajectory.txt" beside
// "rectify/trajectory.txt"); the same file given twice gets "#2".
std::vector<std::string> RowLabels(const std::vector<std::string>& paths,
                                   const std::vector<std::string>& labels) {
  if (!labels.empty()) {
    if (labels.size() != paths.size())
      throw InputError("", 0, "expected one --label per --est file");
    return labels;
  }
  namespace fs = std::filesystem;
  std::vector<std::vector<std::string>> parts;  // each path's components, last first
  for (const std::string& p : paths) {
    std::vector<std::string> c;
    for (fs::path q = fs::path(p).lexically_normal(); !q.empty() && q.has_filename();
         q = q.parent_path()) {
      c.push_back(q.filename().string());
      if (q == q.parent_path()) break;
    }
    parts.push_back(c.empty() ? std::vector<std::string>{p} : c);
  }
  std::vector<size_t> depth(paths.size(), 1);
  const auto label = [&](size_t i) {
    std::string s;
    for (size_t k = std::min(depth[i], parts[i].size()); k > 0; --k)
      s += (s.empty() ? "" : "/") + parts[i][k - 1];
    return s;
  };
  // Every path whose label another file shares takes one more folder, all of a group at once
  // (deepening pair by pair would leave the last of three with the bare file name).
  for (bool changed = true; changed;) {
    changed = false;
    std::vector<bool> deepen(paths.size(), false);
    for (size_t i = 0; i < paths.size(); ++i) {
      for (size_t j = 0; j < paths.size(); ++j) {
        // The same file twice is told apart by "#2" below.
        if (j != i && label(i) == label(j) && parts[i] != parts[j]) deepen[i] = true;
      }
    }
    for (size_t i = 0; i < paths.size(); ++i) {
      if (deepen[i] && depth[i] < parts[i].size()) {
        ++depth[i];
        changed = true;
      }
    }
  }
  std::vector<std::string> out;
  for (size_t i = 0; i < paths.size(); ++i) {
    int same = 1;
    for (size_t j = 0; j < i; ++j) same += label(j) == label(i);
    out.push_back(label(i) + (same > 1 ? "#" + std::to_string(same) : ""));
  }
  return out;
}

eval::TrajectoryInput Load(const std::string& path, const std::string& format,
                           const std::string& times, const SE3& T_b_c) {
  const TrajectoryFormat fmt =
      format == "auto" ? GuessTrajectoryFormat(path) : ParseTrajectoryFormat(format);
  if (!times.empty() && fmt != TrajectoryFormat::kKitti) {
    throw InputError(path, 0, "a times file only goes with KITTI poses");
  }
  TrajectoryFile f = ReadTrajectoryFile(path, fmt, times, T_b_c);
  for (const std::string& w : f.warnings) std::cerr << "rsslam: warning: " << w << "\n";
  return eval::TrajectoryInput{path, std::move(f.poses), std::move(f.frame_index), f.has_times};
}

std::string Fixed(double v, int digits = 4) {
  if (std::isnan(v)) return "-";
  std::ostringstream s;
  s << std::fixed << std::setprecision(digits) << v;
  return s.str();
}

nlohmann::json StatsJson(const eval::ErrorStats& s) {
  auto num = [](double v) { return std::isnan(v) ? nlohmann::json(nullptr) : nlohmann::json(v); };
  return {
      {"n", s.n},          {"rmse", num(s.rmse)}, {"mean", num(s.mean)}, {"median", num(s.median)},
      {"std", num(s.std)}, {"min", num(s.min)},   {"max", num(s.max)},   {"sse", num(s.sse)}};
}

nlohmann::json ResultJson(const eval::EvalResult& r) {
  const Eigen::Quaterniond& q = r.S_ref_est.so3().quaternion();
  const Vec3& t = r.S_ref_est.translation();
  nlohmann::json j = {
      {"estimate", r.est_name},
      {"label", r.label},
      {"reference", r.ref_name},
      {"reference_poses", r.ref_poses},
      {"estimate_poses", r.est_poses},
      {"pairs", r.pairs},
      {"dropped_outside_estimate_span", r.dropped_outside_span},
      {"alignment",
       {{"kind", eval::AlignmentName(r.alignment)},
        {"scale", r.S_ref_est.scale()},
        {"rotation_qxyzw", {q.x(), q.y(), q.z(), q.w()}},
        {"translation", {t.x(), t.y(), t.z()}}}},
      {"ate_translation_m", StatsJson(r.ate_m)},
      {"ate_rotation_deg", StatsJson(r.ate_rot_deg)},
      {"hedborg",
       {{"area_m2", r.hedborg.area_m2},
        {"reference_length_m", r.hedborg.ref_length_m},
        {"per_length_m", r.hedborg.per_length_m}}},
      {"per_pair", {{"key", r.key}, {"error_m", r.error_m}}},
  };
  if (r.rpe) {
    j["rpe"] = {{"pairs", r.rpe->pairs.size()},
                {"translation_m", StatsJson(r.rpe->trans_m)},
                {"rotation_deg", StatsJson(r.rpe->rot_deg)}};
  }
  return j;
}

void PrintTable(const std::vector<eval::EvalResult>& results, const eval::EvalOptions& o,
                const std::string& delta_text) {
  std::cout << "reference " << results.front().ref_name << " (" << results.front().ref_poses
            << " poses); association "
            << (o.association == eval::AssociationKind::kTime ? "time" : "index")
            << (o.resample == eval::ResampleKind::kPchip ? " + PCHIP" : "") << ", alignment "
            << eval::AlignmentName(o.alignment)
            << (o.compute_rpe ? ", RPE delta " + delta_text : "") << "\n";
  // ASCII headers so the columns line up in any terminal.
  const char* header[] = {"estimate", "pairs", "scale", "ATE rmse", "mean",    "median", "std",
                          "min",      "max",   "RPE n", "RPE t",    "RPE deg", "eps/L"};
  const int width[] = {0, 6, 8, 9, 9, 9, 9, 9, 9, 6, 9, 8, 9};
  size_t name_w = 8;
  for (const auto& r : results) name_w = std::max(name_w, r.label.size());
  std::cout << std::left << std::setw(static_cast<int>(name_w)) << header[0] << std::right;
  for (int c = 1; c < 13; ++c) std::cout << ' ' << std::setw(width[c]) << header[c];
  std::cout << "\n";
  for (const auto& r : results) {
    std::cout << std::left << std::setw(static_cast<int>(name_w)) << r.label << std::right;
    const std::string cells[] = {
        std::to_string(r.pairs),
        Fixed(r.S_ref_est.scale(), 4),
        Fixed(r.ate_m.rmse),
        Fixed(r.ate_m.mean),
        Fixed(r.ate_m.median),
        Fixed(r.ate_m.std),
        Fixed(r.ate_m.min),
        Fixed(r.ate_m.max),
        r.rpe ? std::to_string(r.rpe->pairs.size()) : "-",
        r.rpe ? Fixed(r.rpe->trans_m.rmse) : "-",
        r.rpe ? Fixed(r.rpe->rot_deg.rmse, 3) : "-",
        Fixed(r.hedborg.per_length_m),
    };
    for (int c = 1; c < 13; ++c) std::cout << ' ' << std::setw(width[c]) << cells[c - 1];
    std::cout << "\n";
  }
  std::cout << "ATE, RPE t and eps/L (Hedborg area eq. 3.16 / reference length) in metres.";
  for (const auto& r : results) {
    if (r.dropped_outside_span > 0) {
      std::cout << "\n"
                << r.label << ": " << r.dropped_outside_span
                << " reference poses outside the estimate's span were not compared";
    }
  }
  std::cout << "\n";
}

int RunEval(const EvalArgs& a) {
  const SE3 T_b_c = a.body_to_cam.empty() ? SE3() : ParseBodyToCamera(a.body_to_cam);
  if (!a.est_times.empty() && a.est_times.size() != a.est.size()) {
    throw InputError("", 0, "expected one --est-times file per --est file");
  }
  const eval::TrajectoryInput gt = Load(a.gt, a.format, a.gt_times, T_b_c);
  std::vector<eval::TrajectoryInput> ests;
  for (size_t i = 0; i < a.est.size(); ++i) {
    ests.push_back(Load(a.est[i], a.format, a.est_times.empty() ? "" : a.est_times[i], SE3()));
  }

  eval::EvalOptions o;
  bool all_timed = gt.has_times;
  for (const auto& e : ests) all_timed = all_timed && e.has_times;
  if (a.assoc == "auto") {
    o.association = all_timed ? eval::AssociationKind::kTime : eval::AssociationKind::kIndex;
  } else {
    o.association =
        a.assoc == "time" ? eval::AssociationKind::kTime : eval::AssociationKind::kIndex;
  }
  o.resample = a.interp == "pchip" ? eval::ResampleKind::kPchip : eval::ResampleKind::kNone;
  o.alignment = a.align == "sim3"   ? eval::AlignmentKind::kSim3
                : a.align == "se3"  ? eval::AlignmentKind::kSE3
                : a.align == "none" ? eval::AlignmentKind::kNone
                                    : eval::AlignmentKind::kFirstFrame;
  o.time.max_dt_s = a.max_dt_s;
  o.time.offset_s = a.offset_s;
  o.compute_rpe = !a.no_rpe;
  o.rpe.delta = a.delta;
  const bool frames = a.delta_unit == "frames" ||
                      (a.delta_unit == "auto" && o.association == eval::AssociationKind::kIndex);
  o.rpe.unit = frames ? eval::DeltaUnit::kFrames : eval::DeltaUnit::kSeconds;
  std::ostringstream delta_text;
  delta_text << a.delta << (frames ? " frames" : " s");

  const std::vector<std::string> labels = RowLabels(a.est, a.labels);
  std::vector<eval::EvalResult> results;
  for (size_t i = 0; i < ests.size(); ++i) {
    results.push_back(eval::Evaluate(gt, ests[i], o));
    results.back().label = labels[i];
  }
  PrintTable(results, o, delta_text.str());

  if (!a.json_path.empty()) {
    nlohmann::json j = {
        {"reference", a.gt},
        {"settings",
         {{"association", o.association == eval::AssociationKind::kTime ? "time" : "index"},
          {"resample", o.resample == eval::ResampleKind::kPchip ? "pchip" : "none"},
          {"alignment", eval::AlignmentName(o.alignment)},
          {"max_dt_s", o.time.max_dt_s},
          {"offset_s", o.time.offset_s},
          {"rpe_delta", o.compute_rpe ? nlohmann::json(o.rpe.delta) : nlohmann::json(nullptr)},
          {"rpe_delta_unit", frames ? "frames" : "s"}}},
        {"results", nlohmann::json::array()}};
    for (const auto& r : results) j["results"].push_back(ResultJson(r));
    std::ofstream out(a.json_path);
    if (!out) throw InputError(a.json_path, 0, "cannot open file for writing");
    out << j.dump(2) << "\n";
    if (!out) throw InputError(a.json_path, 0, "write failed");
  }
  if (!a.plot_path.empty()) {
    const std::string ext = std::filesystem::path(a.plot_path).extension().string();
    if (ext != ".svg") {
      throw InputError(a.plot_path, 0,
                       "expected a plot file ending in .svg (the only format "
                       "written), found '" +
                           ext + "'");
    }
    eval::WriteComparisonSvg(a.plot_path, results,
                             o.association == eval::AssociationKind::kTime ? "time [s]" : "frame");
  }
  return 0;
}

}  // namespace

void AddEvalCommand(CLI::App& app, Action* action) {
  auto args = std::make_shared<EvalArgs>();
  CLI::App* sub = app.add_subcommand("eval", "Compare trajectories (ATE, RPE, Hedborg error)");
  sub->add_option("--gt", args->gt, "Reference trajectory (TUM, KITTI poses or EuRoC csv)")
      ->required();
  sub->add_option("--est", args->est, "Estimated trajectories, one table row each")
      ->required()
      ->expected(1, -1);
  sub->add_option("--label", args->labels,
                  "Row labels, one per --est (default: the file name, with its parent folders "
                  "where names repeat)")
      ->expected(1, -1);
  sub->add_option("--align", args->align,
                  "sim3 (Horn, with scale; = evo -as), se3 (= evo -a), none, first (first pose)")
      ->check(CLI::IsMember({"sim3", "se3", "none", "first"}))
      ->capture_default_str();
  sub->add_option("--assoc", args->assoc,
                  "time (TUM associate.py), index (frame numbers), auto: time when every file "
                  "has timestamps")
      ->check(CLI::IsMember({"auto", "time", "index"}))
      ->capture_default_str();
  sub->add_option("--interp", args->interp,
                  "none: compare existing poses; pchip: interpolate the estimate at the "
                  "reference's times / indices (thesis §3.2)")
      ->check(CLI::IsMember({"none", "pchip"}))
      ->capture_default_str();
  sub->add_option("--max-dt", args->max_dt_s, "Largest time difference for association [s]")
      ->capture_default_str();
  sub->add_option("--offset", args->offset_s, "Time offset added to the estimates' stamps [s]")
      ->capture_default_str();
  sub->add_option("--delta", args->delta, "RPE delta (evaluate_rpe.py --fixed_delta)")
      ->capture_default_str();
  sub->add_option("--delta-unit", args->delta_unit,
                  "frames or s; auto: s with time association, frames with index association")
      ->check(CLI::IsMember({"auto", "frames", "s"}))
      ->capture_default_str();
  sub->add_flag("--no-rpe", args->no_rpe, "Skip the relative pose error");
  sub->add_option("--format", args->format,
                  "auto (.csv: EuRoC; else by column count), tum, "
                  "kitti, euroc")
      ->check(CLI::IsMember({"auto", "tum", "kitti", "euroc"}))
      ->capture_default_str();
  sub->add_option("--gt-times", args->gt_times, "KITTI times file for --gt");
  sub->add_option("--est-times", args->est_times, "KITTI times files, one per --est");
  sub->add_option("--body-to-cam", args->body_to_cam,
                  "EuRoC reference: T_b_c as 'tx ty tz qx qy qz qw', a row-major 4x4 or a "
                  "calibration file with one (sensor.yaml); the reference becomes T_w_c = "
                  "T_w_b * T_b_c");
  sub->add_option("--json", args->json_path, "Write every figure as JSON");
  sub->add_option("--plot", args->plot_path, "Write an SVG plot (top view + error over time)");
  sub->callback([args, action] { *action = [args] { return RunEval(*args); }; });
}

}  // namespace rsslam::app
