// Internal representation of a Scene (shared by scene.cc, the renderer and the trajectories).
#pragma once

#include <vector>

#include "rsslam/sim/scene.h"
#include "rsslam/sim/texture.h"

namespace rsslam::sim {

struct Scene::Impl {
  SceneBounds bounds;
  std::vector<SceneSurface> surfaces;
  std::vector<SceneBox> boxes;
  std::vector<Mat3> R_b_w;        // per box, the inverse rotation (for the slab test)
  std::vector<double> box_radius; // per box, its bounding-sphere radius (cheap rejection)
  std::vector<int> panels;        // surface indices of the free-standing panels
  std::vector<MipTexture> textures;
  double texels_per_m = 200.0;
};

// Casts the rays o + t · D(x), D(x) = D0 + x · Dx, of one image row (or one sub-sample row)
// from a common origin. Everything that depends only on the origin and the row is computed once
// here, so a ray costs a few multiply-adds per object plus one texture lookup. D need not be
// unit: for D = R_w_c (a, b, 1) the ray parameter t is the camera z-depth.
class RowCaster {
 public:
  RowCaster() = default;
  RowCaster(const Scene::Impl& scene, const Vec3& o, const Vec3& D0, const Vec3& Dx) {
    Reset(scene, o, D0, Dx);
  }
  // Re-targets the caster (reusing its buffers: no allocation once sized for the scene).
  void Reset(const Scene::Impl& scene, const Vec3& o, const Vec3& D0, const Vec3& Dx);
  // Returns false on a miss (or when the origin is outside the room). On a hit, hit->distance is
  // the ray parameter t (metres only if |D| = 1); `footprint_per_t` is the pixel footprint in
  // metres at t = 1 (for the mip level), perpendicular to the ray.
  bool Cast(double x, double footprint_per_t, SceneHit* hit) const;

 private:
  struct BoxRow {
    Vec3 ob, db0, dbx;          // origin and direction in the box frame
    Vec3 ocxd0, ocxdx;          // (c − o) × D, linear in x (bounding-sphere test)
    double ocd0, ocdx, r2;      // (c − o) · D, radius²
  };
  struct PanelRow {
    double num;                 // n · (p0 − o)
    double nd0, ndx;            // n · D, linear in x
  };
  const Scene::Impl* s_ = nullptr;
  Vec3 o_, d0_, dx_;
  bool inside_ = false;
  std::vector<BoxRow> boxes_;
  std::vector<PanelRow> panels_;
};

}  // namespace rsslam::sim
