#include "rsslam/rs/depth_grid.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "rsslam/util/error.h"

namespace rsslam::rs {
namespace {

float MedianOf(std::vector<float>* v) {
  auto mid = v->begin() + v->size() / 2;
  std::nth_element(v->begin(), mid, v->end());
  return *mid;
}

// The keyframe's estimates moved into the frame: estimate s lands nearest to node node_of[s]
// with the frame's inverse depth value[s].
struct NodeEstimates {
  std::vector<int> node_of;
  std::vector<float> value;
};

NodeEstimates MoveEstimatesToNodes(const DepthMap& kf_depth, const PinholeCamera& camera,
                                   const SE3& T_f_kf, int grid_step_px, int gw, int gh,
                                   const DepthGridOptions& options) {
  const Eigen::Matrix3d R = T_f_kf.rotationMatrix();
  const Eigen::Vector3d t = T_f_kf.translation();
  const double half = 0.5 * grid_step_px;
  NodeEstimates e;
  e.node_of.reserve(kf_depth.size() / 8);
  e.value.reserve(kf_depth.size() / 8);
  // The ray of keyframe pixel (x, y) rotated into the frame is R K⁻¹ (x, y, 1)ᵀ, linear in x.
  const Eigen::Matrix3d RKinv = R * camera.Kinv();
  const Eigen::Vector3d ray_dx = RKinv.col(0);
  const int stride = options.sample_stride_px;
  for (int y = 0; y < kf_depth.height; y += stride) {
    const Eigen::Vector3d ray_row = RKinv * Eigen::Vector3d(0.0, y, 1.0);
    for (int x = 0; x < kf_depth.width; x += stride) {
      const int k = kf_depth.index(x, y);
      if (!kf_depth.valid[k] || !(kf_depth.idepth_var[k] <= options.max_idepth_var)) continue;
      float rho = kf_depth.idepth_smoothed[k];
      if (!(rho > 0)) rho = kf_depth.idepth[k];
      if (!(rho > 0) || !std::isfinite(rho)) continue;
      // R (ray / ρ) + t = (R ray + ρ t) / ρ: the projection needs only R ray + ρ t, and the
      // frame's inverse depth is ρ / z of it.
      const Eigen::Vector3d q = ray_row + x * ray_dx + rho * t;
      if (!(q.z() > 1e-9)) continue;  // behind the frame's camera
      const double iz = 1.0 / q.z();
      const double u = camera.fx * q.x() * iz + camera.cx;
      const double v = camera.fy * q.y() * iz + camera.cy;
      if (!(u >= -half && v >= -half && u <= camera.width - 1 + half &&
            v <= camera.height - 1 + half)) {
        continue;
      }
      // The nearest node (u, v ≥ −step / 2, so the rounding argument is not negative).
      const int i = std::min(static_cast<int>(u / grid_step_px + 0.5), gw - 1);
      const int j = std::min(static_cast<int>(v / grid_step_px + 0.5), gh - 1);
      e.node_of.push_back(j * gw + i);
      e.value.push_back(static_cast<float>(rho * iz));
    }
  }
  return e;
}

// Per node, the median of its estimates (counting sort by node); has[n] = 0 where none landed.
void NodeMedians(const NodeEstimates& e, size_t n_nodes, std::vector<float>* idepth,
                 std::vector<uint8_t>* has, DepthGridStats* st) {
  std::vector<int> start(n_nodes + 1, 0);
  for (int n : e.node_of) ++start[n + 1];
  for (size_t n = 0; n < n_nodes; ++n) start[n + 1] += start[n];
  std::vector<float> sorted(e.value.size());
  {
    std::vector<int> fill(start.begin(), start.end() - 1);
    for (size_t s = 0; s < e.value.size(); ++s) sorted[fill[e.node_of[s]]++] = e.value[s];
  }
  idepth->assign(n_nodes, 0.0f);
  has->assign(n_nodes, 0);
  for (size_t n = 0; n < n_nodes; ++n) {
    if (start[n + 1] == start[n]) continue;
    const auto first = sorted.begin() + start[n], last = sorted.begin() + start[n + 1];
    const auto mid = first + (last - first) / 2;
    std::nth_element(first, mid, last);
    (*idepth)[n] = *mid;
    (*has)[n] = 1;
    ++st->valid_nodes;
  }
}

// Holes: ring by ring from the valid 8-neighbours of the previous ring (their mean).
void FillHoleRings(int gw, int gh, int rings, std::vector<float>* idepth_nodes,
                   std::vector<uint8_t>* has_nodes, DepthGridStats* st) {
  std::vector<float>& idepth = *idepth_nodes;
  std::vector<uint8_t>& has = *has_nodes;
  std::vector<float> next = idepth;
  std::vector<uint8_t> next_has = has;
  for (int ring = 0; ring < rings; ++ring) {
    bool changed = false;
    for (int j = 0; j < gh; ++j) {
      for (int i = 0; i < gw; ++i) {
        const size_t n = static_cast<size_t>(j) * gw + i;
        if (has[n]) continue;
        double sum = 0;
        int count = 0;
        for (int dj = -1; dj <= 1; ++dj) {
          for (int di = -1; di <= 1; ++di) {
            const int ii = i + di, jj = j + dj;
            if (ii < 0 || jj < 0 || ii >= gw || jj >= gh) continue;
            const size_t m = static_cast<size_t>(jj) * gw + ii;
            if (has[m]) {
              sum += idepth[m];
              ++count;
            }
          }
        }
        if (count == 0) continue;
        next[n] = static_cast<float>(sum / count);
        next_has[n] = 1;
        ++st->filled_nodes;
        changed = true;
      }
    }
    if (!changed) break;
    idepth = next;
    has = next_has;
  }
}

}  // namespace

void DepthGridOptions::Check() const { CheckOptionRanges(*this, "depth_grid."); }

InverseDepthGrid WarpKeyframeDepthToGrid(const DepthMap& kf_depth, const PinholeCamera& camera,
                                         const SE3& T_f_kf, int grid_step_px,
                                         const DepthGridOptions& options, DepthGridStats* stats) {
  options.Check();
  RSSLAM_CHECK(kf_depth.width == camera.width && kf_depth.height == camera.height);
  DepthGridStats local;
  DepthGridStats& st = stats ? *stats : local;
  st = DepthGridStats{};
  const RectifyGrid grid = RectifyGrid::For(camera.width, camera.height, grid_step_px);
  const int gw = grid.nodes_x, gh = grid.nodes_y;
  const size_t n_nodes = grid.size();

  const NodeEstimates estimates =
      MoveEstimatesToNodes(kf_depth, camera, T_f_kf, grid_step_px, gw, gh, options);
  st.estimates = static_cast<int>(estimates.value.size());
  std::vector<float> idepth;
  std::vector<uint8_t> has;
  NodeMedians(estimates, n_nodes, &idepth, &has, &st);
  if (st.valid_nodes == 0 ||
      st.valid_nodes < options.min_valid_fraction * static_cast<double>(n_nodes)) {
    return {};
  }
  std::vector<float> valid_values;
  valid_values.reserve(st.valid_nodes);
  for (size_t n = 0; n < n_nodes; ++n)
    if (has[n]) valid_values.push_back(idepth[n]);
  const float median = MedianOf(&valid_values);
  st.median_idepth = median;

  FillHoleRings(gw, gh, options.fill_rings, &idepth, &has, &st);

  const float lo = static_cast<float>(median / options.max_ratio_to_median);
  const float hi = static_cast<float>(median * options.max_ratio_to_median);
  InverseDepthGrid out;
  out.grid = grid;
  out.idepth.resize(n_nodes);
  for (size_t n = 0; n < n_nodes; ++n) {
    if (!has[n]) ++st.median_nodes;
    out.idepth[n] = has[n] ? std::clamp(idepth[n], lo, hi) : median;
  }
  return out;
}

}  // namespace rsslam::rs
