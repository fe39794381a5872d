// Synthetic scenes: a closed room (walls, floor, ceiling) with boxes and free-standing panels at
// several depths, every surface a textured rectangle with its own procedural texture.
//
// World frame: y points DOWN (gravity +y), x and z horizontal, so a camera with identity
// rotation looks horizontally along +z with level rows. The room is an axis-aligned box; boxes
// stand on the floor (rotated about the vertical), panels are two-sided rectangles. Every
// surface keeps at least ~0.9 m from the camera's free region, so a camera there never sees
// geometry closer than that and never leaves the room.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "rsslam/geometry/se3.h"

namespace rsslam::sim {

enum class SceneLayout {
  kRoom,        // furnished room ~6 × 5.5 × 3 m: boxes along the walls, panels in front of them
  kBoxes,       // larger room cluttered with many boxes (stacks, columns) at several depths
  kAroundPath,  // a furnished room built around SceneOptions::path_min_w .. path_max_w (a
                // recorded camera path): walls 2 m beyond it, boxes and panels in between
};

// What the surfaces are covered with.
enum class TextureSource {
  kProcedural,  // generated (texture.h)
  kPhotos,      // mosaics of SceneOptions::photo_files (photos.h), procedural where a surface
                // is meant to be nearly uniform (whiteboards)
};

struct SceneOptions {
  SceneLayout layout = SceneLayout::kRoom;
  uint64_t seed = 0;                       // geometry jitter and textures are generated from it
  std::vector<std::string> texture_files;  // optional user photos for the walls (cycled)
  TextureSource textures = TextureSource::kProcedural;
  std::vector<std::string> photo_files;  // the photos of kPhotos (at least one)
  Vec3 path_min_w = Vec3::Zero(), path_max_w = Vec3::Zero();  // kAroundPath: the camera's box
  // Texture resolution (≈ 2.5 px per texel at 1 m with f = 500). The build cost grows with its
  // square, so unit tests with small images should use 60–80 (cost: docs/experiments.md).
  double texels_per_m = 200.0;
  int num_threads = 0;  // texture generation threads; 0 = all cores
  void Check() const;   // throws InputError
};

// A textured rectangle: points origin + a·u + b·v, a ∈ [0, size_u], b ∈ [0, size_v].
struct SceneSurface {
  Vec3 origin_w, u_w, v_w;  // u_w, v_w unit and orthogonal
  Vec3 normal_w;            // = u × v; rooms' faces point inwards, boxes' outwards
  double size_u_m = 0, size_v_m = 0;
  bool two_sided = false;  // panels
  int texture = 0;         // index into the scene's textures
  // Signed distance of a world point from the surface's plane.
  double PlaneDistance(const Vec3& p_w) const { return normal_w.dot(p_w - origin_w); }
};

// An oriented box standing in the room (6 surfaces, outward normals).
struct SceneBox {
  Mat3 R_w_b = Mat3::Identity();
  Vec3 center_w = Vec3::Zero();
  Vec3 half_extent_m = Vec3::Ones();
  int first_surface = 0;  // its faces are surfaces first_surface .. first_surface + 5
};

struct SceneBounds {
  Vec3 room_min_w, room_max_w;  // the room's inside
  Vec3 free_min_w, free_max_w;  // where cameras may move (clear of every object by >= 0.9 m)
};

struct SceneHit {
  double distance = 0;  // along the unit ray, metres
  float intensity = 0;  // grey level [0, 255], mip-filtered to the footprint
  int surface = -1;     // index into Surfaces()
};

class Scene {
 public:
  static Scene Build(const SceneOptions& options);
  // Casts a world ray; returns false on a miss. `footprint_m` is the ray's pixel footprint at
  // distance 1 (for mip-mapped anti-aliasing). Outputs distance along the unit ray and intensity.
  bool Cast(const Vec3& origin_w, const Vec3& dir_w_unit, double footprint_m, double* distance,
            float* intensity) const;
  // The same, also naming the surface hit.
  bool CastHit(const Vec3& origin_w, const Vec3& dir_w_unit, double footprint_m,
               SceneHit* hit) const;

  const std::vector<SceneSurface>& Surfaces() const;
  const std::vector<SceneBox>& Boxes() const;
  const SceneBounds& Bounds() const;
  // True if the point is inside the room (by `margin_m` from its walls) and farther than
  // `margin_m` from every box.
  bool IsFree(const Vec3& p_w, double margin_m = 0.0) const;

  struct Impl;
  std::shared_ptr<const Impl> impl;
};

}  // namespace rsslam::sim
