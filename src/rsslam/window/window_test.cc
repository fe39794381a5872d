// The window bundle adjustment (window.h): its gradient is the energy's derivative for every
// block (poses, velocities, affine brightness, inverse depth); marginalisation reproduces the
// full problem's step and, with first-estimate Jacobians, keeps the 7-dimensional gauge; a
// perturbed window of rendered views converges back to the truth, global and rolling shutter.
#include "rsslam/window/window.h"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <random>
#include <vector>

#include "rsslam/image/gradient.h"
#include "rsslam/testing/tracking_scene.h"
#include "rsslam/window/linearize.h"
#include "rsslam/window/projection.h"
#include "rsslam/window/select.h"

namespace rsslam::window {
namespace {

const PinholeCamera kCamera = PinholeCamera::Centred(320, 240, 250);
constexpr double kReadout = 0.03;

RollingShutterTiming Timing(double readout_s) {
  RollingShutterTiming t;
  t.readout_s = readout_s;
  return t;
}

// Keyframes 0.1 s apart along a constant twist (v, ω) through the room: the motion prior's
// central differences are exact on it.
Vec6 TrueVelocity(int) {
  Vec6 nu;
  nu << 0.8, 0.2, 0.3, 0.2, -0.5, 0.1;
  return nu;
}
SE3 TruePose(int k) { return SE3::Exp(0.1 * k * TrueVelocity(k)); }

// Fronto-parallel panels at several depths before a back wall, with smooth analytic textures
// (wavelengths of 15 px and more), cast exactly at the pixel centres, row by row. The window's
// model is exact there but for bilinear interpolation (a pattern shares its centre's depth, which
// slanted surfaces break), so its optimum is the truth.
class AnalyticRoom {
 public:
  struct View {
    ImageF image;
    ImageF depth;  // z-depth in each row's camera
  };

  View RenderRows(const PinholeCamera& cam, const std::vector<SE3>& T_W_rows) const {
    View v{ImageF(cam.width, cam.height), ImageF(cam.width, cam.height)};
    for (int y = 0; y < cam.height; ++y) {
      const Mat3 R = T_W_rows[y].rotationMatrix();
      const Vec3 o = T_W_rows[y].translation();
      for (int x = 0; x < cam.width; ++x) {
        const Vec3 d = R * Vec3((x - cam.cx) / cam.fx, (y - cam.cy) / cam.fy, 1.0);
        double t_hit = 1e9;
        int hit = 0;
        for (int p = 0; p < kPanels; ++p) {
          const Panel& q = kPanel[p];
          const double t = (q.z - o.z()) / d.z();
          const Vec3 X = o + t * d;
          const bool inside =
              p == 0 || (X.x() > q.x0 && X.x() < q.x1 && X.y() > q.y0 && X.y() < q.y1);
          if (t > 0 && t < t_hit && inside) t_hit = t, hit = p;
        }
        const Vec3 X = o + t_hit * d;
        v.depth(x, y) = static_cast<float>((X - o).dot(R.col(2)));
        v.image(x, y) = static_cast<float>(Texture(hit, X));
      }
    }
    return v;
  }

 private:
  struct Panel {
    double z, x0, x1, y0, y1;
  };
  // Inverse depths from 0.2 to 0.8 per metre: a depth range that breaks the bas-relief
  // ambiguity of rotation and translation a nearly planar scene has.
  static constexpr int kPanels = 5;  // the first is the back wall (unbounded)
  static constexpr Panel kPanel[kPanels] = {{5.0, 0, 0, 0, 0},
                                            {1.3, -0.75, -0.15, -0.6, 0.0},
                                            {1.8, 0.2, 1.0, -0.8, -0.1},
                                            {2.6, -1.2, 0.1, 0.3, 1.1},
                                            {3.6, 0.5, 2.0, 0.2, 1.5}};

  static double Texture(int p, const Vec3& X) {
    // Angular coordinates: every panel shows wavelengths of 40 px and more.
    const double u = X.x() / kPanel[p].z, v = X.y() / kPanel[p].z;
    constexpr double k1 = 2 * M_PI / 0.25, k2 = 2 * M_PI / 0.35, k3 = 2 * M_PI / 0.18,
                     k4 = 2 * M_PI / 0.16;
    return 128 + 35 * std::sin(k1 * u + p) * std::cos(k2 * v + 0.5 * p) +
           25 * std::sin(k3 * (u + 0.6 * v) + 2 * p) + 15 * std::sin(k4 * (0.7 * u - v) + 3 * p);
  }
};

struct Scene {
  std::vector<SE3> poses;
  std::vector<Vec6> velocities;
  std::vector<AnalyticRoom::View> views;
};

// `rolling`: each row rendered from its row's pose under the frame's velocity.
const Scene& Views(bool rolling, int frames) {
  static std::map<std::pair<bool, int>, Scene> cache;
  Scene& s = cache[{rolling, frames}];
  if (!s.views.empty()) return s;
  const AnalyticRoom room;
  const RowTimeModel rows = RowTimeModel::From(Timing(kReadout), kCamera);
  for (int k = 0; k < frames; ++k) {
    s.poses.push_back(TruePose(k));
    s.velocities.push_back(rolling ? TrueVelocity(k) : Vec6::Zero());
    std::vector<SE3> row_poses;
    for (int r = 0; r < kCamera.height; ++r) {
      const double tau = rows.Tau((r - kCamera.cy) / kCamera.fy);
      row_poses.push_back(PoseAtRowTime(s.poses[k], s.velocities[k], rolling ? tau : 0.0));
    }
    s.views.push_back(room.RenderRows(kCamera, row_poses));
  }
  return s;
}

// Known depths away from occlusion boundaries: within 12 px of a depth jump the panels occlude
// each other across the window's baselines, which the test of convergence is not about.
void DropNearDepthEdges(const ImageF& z, DepthMap* d) {
  constexpr int r = 12;
  for (int y = 0; y < z.height(); ++y) {
    for (int x = 0; x < z.width(); ++x) {
      for (int dy = -r; dy <= r && d->valid[d->index(x, y)]; dy += 2) {
        for (int dx = -r; dx <= r; dx += 2) {
          const int xx = std::clamp(x + dx, 0, z.width() - 1),
                    yy = std::clamp(y + dy, 0, z.height() - 1);
          if (std::abs(z(xx, yy) - z(x, y)) > 0.01f * z(x, y)) {
            d->valid[d->index(x, y)] = 0;
            break;
          }
        }
      }
    }
  }
}

// The frames that see point p's pattern unoccluded (known visibility: the true depth at its
// true projection is the point's).
uint64_t Visible(const Scene& s, const WindowPoint& p) {
  const RowTimeModel rows = RowTimeModel::From(Timing(kReadout), kCamera);
  uint64_t mask = 0;
  for (int t = 0; t < static_cast<int>(s.poses.size()); ++t) {
    const Projection q = ProjectPoint(kCamera, rows, {s.poses[p.host], s.velocities[p.host]},
                                      {s.poses[t], s.velocities[t]}, p.u, p.v, p.idepth, false);
    bool seen = q.valid;
    for (int dy = -3; dy <= 3 && seen; ++dy) {
      for (int dx = -3; dx <= 3 && seen; ++dx) {
        const int x = static_cast<int>(std::lround(q.pixel.x())) + dx;
        const int y = static_cast<int>(std::lround(q.pixel.y())) + dy;
        seen = x >= 0 && y >= 0 && x < kCamera.width && y < kCamera.height;
        if (!seen) break;
        const double tau = rows.Tau((y - kCamera.cy) / kCamera.fy);
        const SE3 T_row = PoseAtRowTime(s.poses[t], s.velocities[t], tau);
        const Vec3 X =
            s.poses[p.host] *
            (Vec3((p.u - kCamera.cx) / kCamera.fx, (p.v - kCamera.cy) / kCamera.fy, 1) / p.idepth);
        const double z = (T_row.Inverse() * X).z();
        seen = std::abs(s.views[t].depth(x, y) - z) < 0.02 * z;
      }
    }
    if (seen) mask |= uint64_t{1} << t;
  }
  return mask;
}

WindowOptions TestOptions() {
  WindowOptions o;
  o.num_points = 1200;
  o.max_iterations = 30;
  o.depth_prior_weight = 0.0;
  return o;
}

// The window of `frames` views at their true states, with exact-depth points in every frame.
Window MakeWindow(bool rolling, int frames, const WindowOptions& o) {
  const Scene& s = Views(rolling, frames);
  Window w(o, kCamera, Timing(rolling ? kReadout : 0.0), rolling, false);
  for (int k = 0; k < frames; ++k) {
    w.AddFrame(k, 0.1 * k, s.poses[k], 1.0, s.views[k].image, s.velocities[k]);
  }
  for (int k = 0; k < frames; ++k) {
    DepthMap d = testing::SemiDenseDepth(s.views[k].image, s.views[k].depth, 2.0f);
    DropNearDepthEdges(s.views[k].depth, &d);
    w.AddPoints(k, d, o.num_points / frames);
  }
  for (size_t i = 0; i < w.points().size(); ++i) w.point(i).target_mask = Visible(s, w.points()[i]);
  return w;
}

double PositionErrorM(const SE3& a, const SE3& b) {
  return (a.translation() - b.translation()).norm();
}
double AngleErrorDeg(const SE3& a, const SE3& b) {
  return (a.so3().Inverse() * b.so3()).Log().norm() * 180 / M_PI;
}

void Perturb(Window* w, std::mt19937& rng, double trans_m, double rot_rad, double depth_rel) {
  std::normal_distribution<double> n(0, 1);
  for (int k = 1; k < w->size(); ++k) {
    Vec6 xi;
    xi << trans_m * n(rng), trans_m * n(rng), trans_m * n(rng), rot_rad * n(rng), rot_rad * n(rng),
        rot_rad * n(rng);
    w->frame(k).T_W_k = w->frame(k).T_W_k * SE3::Exp(xi);
  }
  for (size_t i = 0; i < w->points().size(); ++i) w->point(i).idepth *= 1 + depth_rel * n(rng);
}

// A lookup is the bilinear interpolation of the image and of its central-difference gradient
// (one-sided on the border), inside and along every border.
TEST(GradientImage, SamplesTheImageAndItsCentralDifferenceGradient) {
  ImageF img(40, 30);
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> grey(0.0f, 255.0f);
  for (int y = 0; y < img.height(); ++y) {
    for (int x = 0; x < img.width(); ++x) img(x, y) = grey(rng);
  }
  const GradientImage g(img);
  auto gradient = [&](int x, int y) {
    const int xl = std::max(x - 1, 0), xr = std::min(x + 1, img.width() - 1);
    const int yu = std::max(y - 1, 0), yd = std::min(y + 1, img.height() - 1);
    return Eigen::Vector2f((img(xr, y) - img(xl, y)) / static_cast<float>(xr - xl),
                           (img(x, yd) - img(x, yu)) / static_cast<float>(yd - yu));
  };
  std::uniform_real_distribution<double> u(0.0, 38.999), v(0.0, 28.999);
  std::vector<Eigen::Vector2d> at = {{0, 0}, {38.5, 0.25}, {0.75, 28.5}, {38.9, 28.9}, {1, 1}};
  for (int i = 0; i < 300; ++i) at.emplace_back(u(rng), v(rng));
  for (const Eigen::Vector2d& p : at) {
    const int x0 = static_cast<int>(p.x()), y0 = static_cast<int>(p.y());
    const float fx = static_cast<float>(p.x() - x0), fy = static_cast<float>(p.y() - y0);
    const Eigen::Vector2f expect =
        (1 - fy) * ((1 - fx) * gradient(x0, y0) + fx * gradient(x0 + 1, y0)) +
        fy * ((1 - fx) * gradient(x0, y0 + 1) + fx * gradient(x0 + 1, y0 + 1));
    const Eigen::Vector3f s = g.Sample(p.x(), p.y());
    EXPECT_NEAR(s[0], img.Bilinear(p.x(), p.y()), 1e-3) << p.transpose();
    EXPECT_NEAR(s[1], expect.x(), 1e-3) << p.transpose();
    EXPECT_NEAR(s[2], expect.y(), 1e-3) << p.transpose();
  }
}

TEST(Window, SelectsWellSpreadPointsWithTheirFilterDepth) {
  const WindowOptions o = TestOptions();
  const Window w = MakeWindow(false, 3, o);
  EXPECT_GT(static_cast<int>(w.points().size()), 0.6 * o.num_points);
  EXPECT_LE(static_cast<int>(w.points().size()), o.num_points);
  const Scene& s = Views(false, 3);
  int hosted[3] = {0, 0, 0};
  for (const WindowPoint& p : w.points()) {
    ++hosted[p.host];
    const double z = s.views[p.host].depth(static_cast<int>(p.u), static_cast<int>(p.v));
    EXPECT_NEAR(p.idepth, 1.0 / z, 1e-5 / z);
  }
  for (int k = 0; k < 3; ++k) EXPECT_GT(hosted[k], o.num_points / 6) << k;
}

// With several per cell: the cell's strongest gradients, strongest first, the first of each the
// one a single pick would take, and no more cells than the budget.
TEST(Window, SelectionOfSeveralPerCellKeepsTheStrongestFirst) {
  const Scene& s = Views(false, 1);
  const DepthMap d = testing::SemiDenseDepth(s.views[0].image, s.views[0].depth, 2.0f);
  const ImageF& image = s.views[0].image;
  const WindowOptions o = TestOptions();
  const std::vector<Candidate> one = SelectCandidates(image, d, 300, o);
  const std::vector<Candidate> four = SelectCandidates(image, d, 300, o, 4);
  auto g2 = [&](const Candidate& c) { return GradientNorm2At(image, c.x, c.y); };
  ASSERT_GT(one.size(), 150u);
  EXPECT_LE(one.size(), 300u);
  EXPECT_GT(four.size(), 3 * one.size());
  size_t next = 0;  // the first of each cell in `four`
  for (size_t i = 0; i < four.size(); ++i) {
    if (i > 0 && four[i].cell == four[i - 1].cell) {
      EXPECT_LE(g2(four[i]), g2(four[i - 1])) << i;
      continue;
    }
    ASSERT_LT(next, one.size());
    EXPECT_EQ(four[i].x, one[next].x) << i;
    EXPECT_EQ(four[i].y, one[next].y) << i;
    ++next;
  }
  EXPECT_EQ(next, one.size());
}

// Two surfaces meet at x = 160 (inverse depth 0.5 left, 0.25 right) where the grey level steps:
// the step is every row's strongest gradient, and no point is taken within the pattern's reach of
// it unless the edge rule is switched off.
TEST(Window, SelectionSkipsTheFiltersDepthEdges) {
  ImageF img(kCamera.width, kCamera.height);
  DepthMap depth;
  depth.Reset(kCamera.width, kCamera.height);
  for (int y = 0; y < img.height(); ++y) {
    for (int x = 0; x < img.width(); ++x) {
      img(x, y) = static_cast<float>((x < 160 ? 80 : 170) + 10 * std::sin(0.7 * x + 0.5 * y));
      const int i = depth.index(x, y);
      depth.idepth[i] = x < 160 ? 0.5f : 0.25f;
      depth.idepth_var[i] = 1e-6f;
      depth.valid[i] = 1;
    }
  }
  WindowOptions o;
  auto near_edge = [](const std::vector<Candidate>& chosen) {
    int n = 0;
    for (const Candidate& c : chosen) n += std::abs(c.x - 159.5) < 2.5;  // the pattern crosses
    return n;
  };
  const std::vector<Candidate> chosen = SelectCandidates(img, depth, 1000, o);
  EXPECT_GT(static_cast<int>(chosen.size()), 500);
  EXPECT_EQ(near_edge(chosen), 0);
  o.depth_edge_ratio = 10.0;  // off
  EXPECT_GT(near_edge(SelectCandidates(img, depth, 1000, o)), 10);
}

// Bilinear images I = α + βx + γy + δxy (on which bilinear sampling and the central-difference
// gradient are both exact, so the gradient the residuals use is the sampled intensity's
// derivative) and random states, rolling shutter, affine brightness.
struct SmoothWindow {
  std::vector<WindowFrame> frames = std::vector<WindowFrame>(3);
  std::vector<WindowPoint> points;
  WindowOptions options;
  WindowGeometry geometry{kCamera, RowTimeModel::From(Timing(kReadout), kCamera)};

  explicit SmoothWindow(int num_points = 30) {
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> u(-1, 1);
    for (int k = 0; k < 3; ++k) {
      ImageF img(kCamera.width, kCamera.height);
      const double beta = 0.3 + 0.1 * k, gamma = 0.2 - 0.15 * k, delta = 0.002 * (1 - 0.4 * k);
      for (int y = 0; y < img.height(); ++y) {
        for (int x = 0; x < img.width(); ++x) {
          img(x, y) = static_cast<float>(60 + beta * x + gamma * y + delta * x * y);
        }
      }
      frames[k].image = GradientImage(img);
      frames[k].T_W_k = SE3(SO3::Exp(Vec3(u(rng), u(rng), u(rng)) * 0.02), Vec3(0.05 * k, 0, 0));
      frames[k].velocity << 0.3 * u(rng), 0.3 * u(rng), 0.3 * u(rng), u(rng), u(rng), u(rng);
      frames[k].a = 0.05 * u(rng);
      frames[k].b = 3 * u(rng);
    }
    options.huber_grey = 1e9;  // quadratic
    options.outlier_energy = 1e12;
    for (int i = 0; i < num_points; ++i) {
      WindowPoint p = MakePoint(frames[i % 3], i % 3, 60 + (i * 37) % 200, 50 + (i * 53) % 140,
                                0.5 + 0.1 * u(rng), options);
      p.prior_weight = 10;
      p.idepth_prior = p.idepth * 1.05;
      points.push_back(p);
    }
  }
};

// A state variable moved by eps: frame f's dimension k (kFrameDim of them), or with f = −1 the
// point's inverse depth.
void Move(SmoothWindow* w, int point, int f, int k, double eps) {
  if (f < 0) {
    w->points[point].idepth += eps;
    return;
  }
  VecF d = VecF::Zero();
  d(k) = eps;
  WindowFrame& fr = w->frames[f];
  fr.T_W_k = fr.T_W_k * SE3::Exp(d.segment<6>(kPoseDims));
  fr.velocity += d.segment<6>(kVelocityDims);
  fr.a += d(kAffineDims);
  fr.b += d(kAffineDims + 1);
}

// Every residual's Jacobian row against central differences of the residual, for every block:
// the host's and target's poses, velocities and affine pairs (row times included), the inverse
// depth. The pattern's centre is exact; its other pixels share the centre's geometric Jacobian.
TEST(Window, ResidualJacobiansMatchFiniteDifferencesForEveryBlock) {
  const SmoothWindow base;
  int checked = 0;
  for (int i = 0; i < static_cast<int>(base.points.size()); ++i) {
    const int h = base.points[i].host, t = (h + 1) % 3;
    PatternResidual res[kPatternSize];
    ASSERT_TRUE(EvaluatePattern(base.geometry, base.options, base.points[i], base.frames[h],
                                base.frames[t], true, res));
    for (int var = -1; var < 2 * kFrameDim; ++var) {
      const int f = var < 0 ? -1 : var < kFrameDim ? h : t, k = var < 0 ? 0 : var % kFrameDim;
      // Steps large enough that the float images' rounding does not dominate.
      const double eps = f < 0 ? 1e-3 : k < kVelocityDims ? 1e-3 : k < kAffineDims ? 1e-2 : 1e-3;
      PatternResidual rp[kPatternSize], rm[kPatternSize];
      SmoothWindow plus = base, minus = base;
      Move(&plus, i, f, k, eps);
      Move(&minus, i, f, k, -eps);
      ASSERT_TRUE(EvaluatePattern(plus.geometry, plus.options, plus.points[i], plus.frames[h],
                                  plus.frames[t], false, rp));
      ASSERT_TRUE(EvaluatePattern(minus.geometry, minus.options, minus.points[i], minus.frames[h],
                                  minus.frames[t], false, rm));
      for (int q = 0; q < kPatternSize; ++q) {
        // The pattern's other pixels share the centre's geometric Jacobian (approximate there).
        if (q != 4 && f >= 0 && k < kAffineDims) continue;
        if (q != 4 && f < 0) continue;
        const double num = (rp[q].r - rm[q].r) / (2 * eps);
        const double ana = f < 0 ? res[q].J_d : var < kFrameDim ? res[q].J_h(k) : res[q].J_t(k);
        EXPECT_NEAR(ana, num, 2e-3 * std::abs(num) + 0.01)
            << "point " << i << " pattern " << q << " var " << var;
        ++checked;
      }
    }
  }
  EXPECT_GT(checked, 800);
}

// The pattern's pixels by the centre's local affine map stay within 0.005 px of each pixel's own
// projection (rolling shutter, random states, the random points of the fixture).
TEST(Window, PatternPixelsFollowTheirOwnProjections) {
  const SmoothWindow w;
  double worst_px = 0;
  for (const WindowPoint& p : w.points) {
    const WindowFrame &h = w.frames[p.host], &t = w.frames[(p.host + 1) % 3];
    const FramePose hp{h.T_W_k, h.velocity}, tp{t.T_W_k, t.velocity};
    const Projection centre =
        ProjectPoint(w.geometry.camera, w.geometry.rows, hp, tp, p.u, p.v, p.idepth, false);
    Eigen::Vector2d px[kPatternSize];
    ASSERT_TRUE(PatternPixels(w.geometry, p, h, t, centre, px));
    for (int q = 0; q < kPatternSize; ++q) {
      const Projection exact =
          ProjectPoint(w.geometry.camera, w.geometry.rows, hp, tp, p.u + kPattern[q][0],
                       p.v + kPattern[q][1], p.idepth, false, 6);
      worst_px = std::max(worst_px, (exact.pixel - px[q]).norm());
    }
  }
  std::printf("worst pattern pixel offset: %.2g px\n", worst_px);
  EXPECT_LT(worst_px, 5e-3);
  EXPECT_GT(worst_px, 0.0);  // an approximation, not the exact projection by another name
}

// The normal equations are the residuals' Σ w J r and Σ w J Jᵀ, each in its place, whether the
// points are summed in one range or in several (one per thread).
void ExpectNormalEquationsCollectEveryResidual(int num_threads) {
  SmoothWindow w(300);
  w.options.num_threads = num_threads;
  const std::vector<uint64_t> active(w.points.size(), ~uint64_t{0});
  NormalEquations ne;
  ne.Reset(3);
  const double energy = PhotometricEnergy(w.frames, w.points, active, w.geometry, w.options, &ne);
  ASSERT_EQ(ne.points.size(), w.points.size());
  Eigen::VectorXd b = Eigen::VectorXd::Zero(3 * kFrameDim);
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(3 * kFrameDim, 3 * kFrameDim);
  double e = 0;
  for (size_t i = 0; i < w.points.size(); ++i) {
    const WindowPoint& p = w.points[i];
    e += 0.5 * p.prior_weight * std::pow(p.idepth - p.idepth_prior, 2);
    double b_d = p.prior_weight * (p.idepth - p.idepth_prior);
    for (int t = 0; t < 3; ++t) {
      PatternResidual res[kPatternSize];
      if (t == p.host ||
          !EvaluatePattern(w.geometry, w.options, p, w.frames[p.host], w.frames[t], true, res))
        continue;
      for (const PatternResidual& q : res) {
        e += q.energy;
        b.segment<kFrameDim>(p.host * kFrameDim) += q.weight * q.r * q.J_h;
        b.segment<kFrameDim>(t * kFrameDim) += q.weight * q.r * q.J_t;
        H.block<kFrameDim, kFrameDim>(p.host * kFrameDim, t * kFrameDim) +=
            q.weight * q.J_h * q.J_t.transpose();
        b_d += q.weight * q.r * q.J_d;
      }
    }
    ASSERT_EQ(ne.points[i].point, static_cast<int>(i));
    EXPECT_NEAR(ne.points[i].b_d, b_d, 1e-9 * (1 + std::abs(b_d))) << i;
  }
  EXPECT_NEAR(energy, e, 1e-9 * e);
  EXPECT_LT((ne.b - b).norm(), 1e-9 * b.norm());
  for (int a = 0; a < 3; ++a) {
    for (int c = 0; c < 3; ++c) {
      if (a == c) continue;
      const Eigen::MatrixXd blk = ne.H.block<kFrameDim, kFrameDim>(a * kFrameDim, c * kFrameDim);
      const Eigen::MatrixXd exp =
          H.block<kFrameDim, kFrameDim>(a * kFrameDim, c * kFrameDim) +
          H.block<kFrameDim, kFrameDim>(c * kFrameDim, a * kFrameDim).transpose();
      EXPECT_LT((blk - exp).norm(), 1e-9 * (1 + exp.norm())) << a << c;
    }
  }
}

TEST(Window, NormalEquationsCollectEveryResidual) { ExpectNormalEquationsCollectEveryResidual(1); }

TEST(Window, NormalEquationsCollectEveryResidualOverThreeThreads) {
  ExpectNormalEquationsCollectEveryResidual(3);
}

// The residuals' sums with explicit Jacobians (EvaluatePattern), every block of the frames'
// system and every point's block, to check the collected normal equations against.
struct ExplicitSums {
  Eigen::MatrixXd H;
  Eigen::VectorXd b;
  std::vector<double> H_dd;
  std::vector<std::map<int, VecF>> H_fd;  // per point: frame → ∂²E/∂x_f∂ρ
};
ExplicitSums SumsOf(const SmoothWindow& w) {
  const int n = static_cast<int>(w.frames.size()) * kFrameDim;
  ExplicitSums s{Eigen::MatrixXd::Zero(n, n), Eigen::VectorXd::Zero(n), {}, {}};
  for (const WindowPoint& p : w.points) {
    double H_dd = p.prior_weight;
    std::map<int, VecF> H_fd{{p.host, VecF::Zero()}};
    for (int t = 0; t < static_cast<int>(w.frames.size()); ++t) {
      PatternResidual res[kPatternSize];
      if (t == p.host ||
          !EvaluatePattern(w.geometry, w.options, p, w.frames[p.host], w.frames[t], true, res))
        continue;
      const int h = p.host * kFrameDim, tt = t * kFrameDim;
      H_fd[t] = VecF::Zero();
      for (const PatternResidual& q : res) {
        s.H.block<kFrameDim, kFrameDim>(h, h) += q.weight * q.J_h * q.J_h.transpose();
        s.H.block<kFrameDim, kFrameDim>(tt, tt) += q.weight * q.J_t * q.J_t.transpose();
        s.H.block<kFrameDim, kFrameDim>(h, tt) += q.weight * q.J_h * q.J_t.transpose();
        s.H.block<kFrameDim, kFrameDim>(tt, h) += q.weight * q.J_t * q.J_h.transpose();
        s.b.segment<kFrameDim>(h) += q.weight * q.r * q.J_h;
        s.b.segment<kFrameDim>(tt) += q.weight * q.r * q.J_t;
        H_fd[p.host] += q.weight * q.J_d * q.J_h;
        H_fd[t] += q.weight * q.J_d * q.J_t;
        H_dd += q.weight * q.J_d * q.J_d;
      }
    }
    s.H_dd.push_back(H_dd);
    s.H_fd.push_back(H_fd);
  }
  return s;
}

// Each set of collected dimensions gives the full system's entries on those dimensions (the
// sums' reduced forms: only the pose and the velocities, only the pose, the affine pair beside
// it) and nothing on the others.
TEST(Window, NormalEquationsOfEveryDimensionSetMatchTheExplicitJacobians) {
  const SmoothWindow w;
  const ExplicitSums full = SumsOf(w);
  const std::vector<uint64_t> active(w.points.size(), ~uint64_t{0});
  const std::vector<std::pair<FrameDims, std::vector<int>>> sets = {
      {FrameDims::kAll, {kEveryDim.begin(), kEveryDim.end()}},
      {FrameDims::kPose, {kPoseOnlyDims.begin(), kPoseOnlyDims.end()}},
      {FrameDims::kPoseAffine, {kPoseAffineDims.begin(), kPoseAffineDims.end()}},
      {FrameDims::kPoseVelocity, {kPoseVelocityDims.begin(), kPoseVelocityDims.end()}}};
  for (const auto& [dims, list] : sets) {
    SCOPED_TRACE(list.size());
    NormalEquations ne;
    ne.Reset(3, dims);
    PhotometricEnergy(w.frames, w.points, active, w.geometry, w.options, &ne);
    std::vector<bool> collected(kFrameDim, false);
    for (const int d : list) collected[d] = true;
    const double scale = full.H.norm();
    int compared = 0;
    for (int i = 0; i < ne.H.rows(); ++i) {
      for (int j = 0; j < ne.H.cols(); ++j) {
        const bool both = collected[i % kFrameDim] && collected[j % kFrameDim];
        ASSERT_NEAR(ne.H(i, j), both ? full.H(i, j) : 0.0, 1e-10 * scale) << i << " " << j;
        compared += both;
      }
      const double b = collected[i % kFrameDim] ? full.b(i) : 0.0;
      ASSERT_NEAR(ne.b(i), b, 1e-10 * full.b.norm()) << i;
    }
    EXPECT_EQ(compared, 9 * static_cast<int>(list.size() * list.size()));
    ASSERT_EQ(ne.points.size(), w.points.size());
    for (size_t k = 0; k < ne.points.size(); ++k) {
      EXPECT_NEAR(ne.points[k].H_dd, full.H_dd[k], 1e-10 * full.H_dd[k]) << k;
      ASSERT_EQ(ne.points[k].H_fd.size(), full.H_fd[k].size()) << k;
      for (const auto& [f, v] : ne.points[k].H_fd) {
        const VecF& e = full.H_fd[k].at(f);
        for (int d = 0; d < kFrameDim; ++d) {
          EXPECT_NEAR(v(d), collected[d] ? e(d) : 0.0, 1e-10 * (1 + e.norm())) << k << " " << d;
        }
      }
    }
  }
}

// Marginalising a frame whose points are the only ones that see it (no sparsification) leaves
// the Gauss–Newton step of the other frames exactly as the full problem's.
TEST(Window, MarginalisationReproducesTheFullSolution) {
  WindowOptions o = TestOptions();
  Window w = MakeWindow(false, 4, o);
  for (size_t i = 0; i < w.points().size(); ++i) {
    if (w.points()[i].host != 0) w.point(i).target_mask &= ~uint64_t{1};
    w.point(i).prior_weight = 1e4;  // keeps the scale
  }
  std::mt19937 rng(1);
  Perturb(&w, rng, 0.005, 0.003, 0.0);
  const Eigen::VectorXd full = w.GaussNewtonStep();
  w.MarginalizeOldest(Window::PriorGradient::kKept);
  ASSERT_TRUE(w.has_prior());
  const Eigen::VectorXd marg = w.GaussNewtonStep();
  ASSERT_EQ(marg.size(), full.size() - kFrameDim);
  const Eigen::VectorXd expect = full.tail(marg.size());
  EXPECT_LT((marg - expect).norm(), 1e-6 * expect.norm()) << marg.transpose() << "\n"
                                                          << expect.transpose();
}

// The pose blocks' eigenvalues below `rel` × the largest.
int NullDimensions(const Eigen::MatrixXd& H, int frames, double rel, double* smallest_above) {
  Eigen::MatrixXd P(6 * frames, 6 * frames);
  for (int a = 0; a < frames; ++a) {
    for (int b = 0; b < frames; ++b)
      P.block<6, 6>(6 * a, 6 * b) = H.block<6, 6>(kFrameDim * a, kFrameDim * b);
  }
  const Eigen::VectorXd ev = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(P).eigenvalues();
  int n = 0;
  *smallest_above = 0;
  for (int i = 0; i < ev.size(); ++i) {
    if (std::abs(ev(i)) < rel * ev.maxCoeff()) {
      ++n;
    } else if (*smallest_above == 0) {
      *smallest_above = ev(i) / ev.maxCoeff();
    }
  }
  return n;
}

// Monocular: 6 rigid + 1 scale directions cost nothing. After a marginalisation and a move of
// the frames, the prior and the live residuals still agree on them with first-estimate Jacobians;
// re-linearised at the moved frames they do not, and the gauge loses directions.
TEST(Window, FirstEstimateJacobiansKeepTheSevenDimensionalGauge) {
  WindowOptions o = TestOptions();
  o.gauge_prior_weight = 0;
  Window w = MakeWindow(false, 4, o);
  double next = 0;
  const double kZero = 1e-9;
  EXPECT_EQ(NullDimensions(w.ReducedHessian(), 4, kZero, &next), 7);
  std::printf("before: next eigenvalue %.3g\n", next);
  w.MarginalizeOldest();
  std::mt19937 rng(2);
  Perturb(&w, rng, 0.01, 0.01, 0.0);
  const int fej = NullDimensions(w.ReducedHessian(), 3, kZero, &next);
  std::printf("FEJ: %d null directions, next eigenvalue %.3g\n", fej, next);
  EXPECT_EQ(fej, 7);
  w.ForgetFirstEstimates();
  const int relinearised = NullDimensions(w.ReducedHessian(), 3, kZero, &next);
  std::printf("re-linearised: %d null directions, next eigenvalue %.3g\n", relinearised, next);
  EXPECT_LT(relinearised, 7);
}

// Rolling shutter: the velocities are held by the motion prior (exact on the constant twist, so
// held tightly here); photometry alone leaves them and the poses a weak direction (the readout
// degeneracy), along which 5 frames of 320×240 place the positions to 0.5 mm.
void ExpectConverges(bool rolling) {
  WindowOptions o = TestOptions();
  o.motion_prior_sigma_rad_s = 0.05;
  const double position_tolerance_m = rolling ? 5e-4 : 1e-4;
  Window w = MakeWindow(rolling, 5, o);
  const Scene& s = Views(rolling, 5);
  std::mt19937 rng(3);
  Perturb(&w, rng, 0.005, 0.004, 0.03);
  if (rolling) {
    for (int k = 0; k < w.size(); ++k) w.frame(k).velocity = s.velocities[k] * 1.2;
  }
  const OptimizeReport r = w.Optimize();
  std::printf("energy %.1f -> %.1f in %d iterations, %d residuals\n", r.energy_before,
              r.energy_after, r.iterations, r.residuals);
  // Monocular: the scale is the gauge's; compare positions relative to frame 0 after the best
  // scale.
  double num = 0, den = 0;
  for (int k = 1; k < w.size(); ++k) {
    const Vec3 e = (w.frame(0).T_W_k.Inverse() * w.frame(k).T_W_k).translation();
    const Vec3 t = (s.poses[0].Inverse() * s.poses[k]).translation();
    num += e.dot(t);
    den += e.dot(e);
  }
  const double scale = num / den;
  for (int k = 1; k < w.size(); ++k) {
    SE3 est = w.frame(0).T_W_k.Inverse() * w.frame(k).T_W_k;
    est.translation() *= scale;
    const SE3 truth = s.poses[0].Inverse() * s.poses[k];
    std::printf("frame %d: %.4f mm, %.4f deg\n", k, 1e3 * PositionErrorM(est, truth),
                AngleErrorDeg(est, truth));
    EXPECT_LT(PositionErrorM(est, truth), position_tolerance_m) << k;
    EXPECT_LT(AngleErrorDeg(est, truth), 0.01) << k;
    if (rolling) {
      const Vec6 d = w.frame(k).velocity - s.velocities[k];
      EXPECT_LT(d.tail<3>().norm(), 0.02 * s.velocities[k].tail<3>().norm()) << k;
      EXPECT_LT(d.head<3>().norm() * scale, 0.02 * s.velocities[k].head<3>().norm()) << k;
    }
  }
}

TEST(Window, PerturbedGlobalShutterWindowConverges) { ExpectConverges(false); }

TEST(Window, PerturbedRollingShutterWindowRecoversPosesAndVelocities) { ExpectConverges(true); }

}  // namespace
}  // namespace rsslam::window
