#include "rsslam/experiments/sim_truth.h"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <utility>
#include <vector>

#include "rsslam/image/image_io.h"
#include "rsslam/io/trajectory_io.h"
#include "rsslam/rs/trajectory_motion.h"
#include "rsslam/util/error.h"

namespace rsslam::experiments {
namespace {

// The path of `subfolder`/NNNNNN.png of the frame at time t_s (NNNNNN: its index in times.txt).
std::function<std::string(double)> FramePathAt(const std::string& folder,
                                               const std::string& subfolder) {
  const std::string times_path = folder + "/times.txt";
  std::ifstream in(times_path);
  if (!in) throw InputError(times_path, 0, "cannot read the frame times");
  std::vector<std::pair<double, long long>> frames;  // (t, index)
  long long index = 0;
  double t = 0;
  int line = 0;
  for (std::string text; std::getline(in, text);) {
    ++line;
    if (text.empty() || text[0] == '#') continue;
    std::istringstream ss(text);
    if (!(ss >> index >> t)) throw InputError(times_path, line, "expected 'index time_s'");
    frames.emplace_back(t, index);
  }
  if (frames.empty()) throw InputError(times_path, 0, "expected at least one frame");
  return [folder, subfolder, frames](double t_s) {
    auto best = frames.begin();
    for (auto it = frames.begin(); it != frames.end(); ++it) {
      if (std::abs(it->first - t_s) < std::abs(best->first - t_s)) best = it;
    }
    if (std::abs(best->first - t_s) > 1e-4)
      throw InputError(folder + "/times.txt", 0, "no frame at time " + std::to_string(t_s));
    char name[32];
    std::snprintf(name, sizeof(name), "/%06lld.png", best->second);
    return folder + "/" + subfolder + name;
  };
}

}  // namespace

std::function<ImageF(double)> DepthSource(const std::string& folder) {
  const auto path_at = FramePathAt(folder, "depth");
  return [path_at](double t_s) {
    const std::string path = path_at(t_s);
    const LoadedImage loaded = LoadImageGrey(path);
    if (loaded.bit_depth != 16) throw InputError(path, 0, "expected a 16-bit depth PNG");
    ImageF z = loaded.grey;
    // LoadImageGrey scales 16-bit values by 255 / 65535.
    const float to_m = static_cast<float>(65535.0 / 255.0 / 5000.0);
    for (int y = 0; y < z.height(); ++y) {
      float* row = z.row(y);
      for (int x = 0; x < z.width(); ++x) row[x] *= to_m;
    }
    return z;
  };
}

std::function<ImageF(double)> ImageSource(const std::string& folder) {
  const auto path_at = FramePathAt(folder, "images");
  return [path_at](double t_s) { return LoadImageGrey(path_at(t_s)).grey; };
}

std::function<SE3(double)> MotionSource(const std::string& trajectory_path) {
  Trajectory poses = ReadTumTrajectory(trajectory_path).poses;
  if (poses.empty()) throw InputError(trajectory_path, 0, "expected at least one pose");
  return [poses](double t_s) { return rs::PoseAt(poses, t_s); };
}

}  // namespace rsslam::experiments
