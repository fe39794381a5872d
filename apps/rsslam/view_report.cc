#include "view_report.h"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <set>

#include "rsslam/io/trajectory_io.h"
#include "rsslam/util/error.h"
#include "view_assets.h"
#include "view_json.h"
#include "view_run.h"

namespace rsslam::app {
namespace {

namespace fs = std::filesystem;

struct PreparedRun {
  ViewRun run;
  Sim3 S;                                // applied to everything of the run
  std::optional<eval::EvalResult> eval;  // against the ground truth
  std::string aligned_to;                // "ground truth", "run 1" or "" (not aligned)
};

std::string DefaultName(const std::string& dir) {
  fs::path p = fs::path(dir).lexically_normal();
  if (p.filename().empty()) p = p.parent_path();
  const std::string base = p.filename().string();
  // A stability or demo seed folder says little alone: prefix its experiment.
  if (base.rfind("seed_", 0) == 0 && p.has_parent_path()) {
    const fs::path up =
        p.parent_path().filename() == "runs" ? p.parent_path().parent_path() : p.parent_path();
    if (!up.filename().empty()) return up.filename().string() + " " + base;
  }
  return base.empty() ? dir : base;
}

Trajectory Transformed(const Trajectory& T_w_c, const Sim3& S) {
  Trajectory out;
  for (const StampedPose& p : T_w_c) {
    out.push_back({p.t, SE3(S.so3() * p.T_w_c.so3(), S * p.T_w_c.translation())});
  }
  return out;
}

eval::TrajectoryInput AsInput(const std::string& name, const Trajectory& poses) {
  eval::TrajectoryInput in{name, poses, {}, true};
  for (size_t i = 0; i < poses.size(); ++i) in.frame_index.push_back(static_cast<long long>(i));
  return in;
}

// `rsslam eval`'s defaults: time association (0.02 s), Sim(3), RPE over 1 s.
void Align(PreparedRun& p, const eval::TrajectoryInput& reference, const std::string& label,
           bool keep_errors) {
  try {
    eval::EvalResult r =
        eval::Evaluate(reference, AsInput(p.run.name, p.run.trajectory), eval::EvalOptions());
    p.S = r.S_ref_est;
    p.aligned_to = label;
    if (keep_errors) p.eval = std::move(r);
  } catch (const InputError& e) {
    p.run.notes.push_back("not aligned to the " + label + ": " + e.what());
  }
}

void CopyInto(const fs::path& from, const fs::path& to) {
  std::error_code ec;
  if (fs::exists(to) && fs::equivalent(from, to, ec)) return;
  fs::copy_file(from, to, fs::copy_options::overwrite_existing, ec);
  if (ec) throw InputError(to.string(), 0, "cannot write file (" + ec.message() + ")");
}

void WriteBytes(const fs::path& path, const unsigned char* data, size_t size) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  if (!out) throw InputError(path.string(), 0, "cannot write file");
}

void WriteAssets(const fs::path& out) {
  bool have_three = false;
  for (size_t i = 0; i < kViewAssetCount; ++i) {
    have_three = have_three || std::string(kViewAssets[i].name) == "three.min.js";
    WriteBytes(out / kViewAssets[i].name, kViewAssets[i].data, kViewAssets[i].size);
  }
  if (!have_three) {
    throw InputError("", 0,
                     "this rsslam was built without three.js: install libjs-three "
                     "(scripts/install-deps.sh), configure and build again");
  }
}

nlohmann::json RunJson(const PreparedRun& p, size_t index, int64_t budget, const fs::path& out) {
  const ViewRun& run = p.run;
  nlohmann::json j = {{"name", run.name},
                      {"dir", run.dir},
                      {"aligned_to", p.aligned_to},
                      {"scale", p.S.scale()},
                      {"camera", CameraJson(run.summary)},
                      {"trajectory", PosesJson(run.trajectory, p.S)},
                      {"keyframes", PosesJson(run.keyframes, p.S)},
                      {"frames", FramesJson(run)},
                      {"points", PointsJson(run.points, p.S, budget, 1 + index)},
                      {"eval", p.eval ? EvalJson(*p.eval) : nlohmann::json()},
                      {"notes", run.notes},
                      {"rs_frame", nullptr}};
  if (run.summary.is_object()) {
    const auto& s = run.summary;
    const nlohmann::json mode =
        s.contains("options") && s["options"].contains("rolling_shutter")
            ? s["options"]["rolling_shutter"].value("mode", nlohmann::json())
            : nlohmann::json();
    j["summary"] = {{"frames", s.value("frames", 0)},
                    {"tracked", s.value("tracked", 0)},
                    {"lost", s.value("lost", 0)},
                    {"keyframes", s.value("keyframes", 0)},
                    {"frames_per_s", s.value("frames_per_s", 0.0)},
                    {"rolling_shutter", mode}};
  }
  if (run.rs_frame.is_object()) {
    const std::string stem = "run" + std::to_string(index + 1) + "_rs_";
    CopyInto(fs::path(run.dir) / "rs_frame_raw.png", out / (stem + "raw.png"));
    CopyInto(fs::path(run.dir) / "rs_frame_rectified.png", out / (stem + "rectified.png"));
    j["rs_frame"] = run.rs_frame;
    j["rs_frame"]["raw"] = stem + "raw.png";
    j["rs_frame"]["rectified"] = stem + "rectified.png";
  }
  return j;
}

std::vector<PreparedRun> PrepareRuns(const ViewReportRequest& request) {
  std::vector<PreparedRun> runs;
  std::set<std::string> names;
  for (const ViewRunSource& source : request.runs) {
    std::string name = source.name.empty() ? DefaultName(source.dir) : source.name;
    if (names.count(name)) name += " (" + std::to_string(runs.size() + 1) + ")";
    names.insert(name);
    runs.push_back({ReadViewRun(source.dir, name), Sim3(), std::nullopt, ""});
  }
  for (size_t i = 0; i < runs.size(); ++i) {
    if (request.gt) {
      Align(runs[i], *request.gt, "ground truth", true);
    } else if (i > 0 && runs[0].run.trajectory.size() >= 3) {
      Align(runs[i], AsInput(runs[0].run.name, runs[0].run.trajectory), "run 1", false);
    }
  }
  return runs;
}

// Each run's share of the point budget: equal shares, a run with fewer points leaving the rest
// to the others.
std::vector<int64_t> PointBudgets(const std::vector<PreparedRun>& runs, int64_t total) {
  std::vector<size_t> order(runs.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](size_t a, size_t b) {
    return runs[a].run.points.size() < runs[b].run.points.size();
  });
  std::vector<int64_t> budget(runs.size(), 0);
  int64_t left = std::max<int64_t>(total, 0);
  for (size_t k = 0; k < order.size(); ++k) {
    const int64_t share = left / static_cast<int64_t>(order.size() - k);
    budget[order[k]] = std::min<int64_t>(share, runs[order[k]].run.points.size());
    left -= budget[order[k]];
  }
  return budget;
}

nlohmann::json TableJson(const ViewTable& t) {
  return {{"title", t.title}, {"header", t.header}, {"rows", t.rows}, {"notes", t.notes}};
}

}  // namespace

eval::TrajectoryInput LoadViewGroundTruth(const std::string& path) {
  TrajectoryFile f = ReadTrajectoryFile(path, GuessTrajectoryFormat(path));
  for (const std::string& w : f.warnings) std::cerr << "rsslam: warning: " << w << "\n";
  return eval::TrajectoryInput{path, std::move(f.poses), std::move(f.frame_index), f.has_times};
}

std::string WriteViewReport(const ViewReportRequest& request) {
  if (request.runs.empty()) throw InputError("", 0, "expected at least one run folder");
  const fs::path out(request.out_dir);
  std::error_code ec;
  fs::create_directories(out, ec);
  if (ec)
    throw InputError(out.string(), 0, "cannot create the report folder (" + ec.message() + ")");
  WriteAssets(out);
  const std::vector<PreparedRun> runs = PrepareRuns(request);

  nlohmann::json j = {{"title", request.title}, {"gt", nullptr}, {"runs", nlohmann::json::array()}};
  std::vector<Trajectory> aligned;
  const std::vector<int64_t> budgets = PointBudgets(runs, request.max_points);
  for (size_t i = 0; i < runs.size(); ++i) {
    j["runs"].push_back(RunJson(runs[i], i, budgets[i], out));
    aligned.push_back(Transformed(runs[i].run.trajectory, runs[i].S));
    for (const std::string& note : runs[i].run.notes)
      std::cerr << "rsslam: view: " << runs[i].run.name << ": " << note << "\n";
  }
  if (request.gt) {
    j["gt"] = PosesJson(request.gt->poses, Sim3());
    j["gt"]["name"] = fs::path(request.gt->name).filename().string();
    aligned.push_back(request.gt->poses);
  }
  const Vec3 up = UpDirection(aligned);
  j["up"] = {up.x(), up.y(), up.z()};
  j["tables"] = nlohmann::json::array();
  for (const ViewTable& t : request.tables) j["tables"].push_back(TableJson(t));
  j["images"] = nlohmann::json::array();
  for (const ViewImage& im : request.images) {
    const std::string name = fs::path(im.path).filename().string();
    CopyInto(im.path, out / name);
    j["images"].push_back({{"src", name}, {"caption", im.caption}});
  }
  std::ofstream data(out / "data.js", std::ios::trunc);
  data << "window.RSSLAM_REPORT = " << j.dump() << ";\n";
  if (!data) throw InputError((out / "data.js").string(), 0, "cannot write file");
  return (out / "index.html").string();
}

}  // namespace rsslam::app
