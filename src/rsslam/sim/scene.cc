#include "rsslam/sim/scene.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <thread>

#include "rsslam/image/image_io.h"
#include "rsslam/sim/random.h"
#include "rsslam/sim/scene_impl.h"
#include "rsslam/util/error.h"

namespace rsslam::sim {

void SceneOptions::Check() const {
  if (!(texels_per_m >= 10.0 && texels_per_m <= 2000.0))
    throw InputError("", 0, "scene texture resolution must be in [10, 2000] texels per metre");
  if (num_threads < 0) throw InputError("", 0, "scene threads must be >= 0");
  for (const std::string& f : texture_files) {
    if (f.empty()) throw InputError("", 0, "empty texture file name");
  }
  if (textures == TextureSource::kPhotos && photo_files.empty())
    throw InputError("", 0, "photo textures need at least one photo file");
  if (layout == SceneLayout::kAroundPath) {
    const Vec3 size = path_max_w - path_min_w;
    if (!(size.minCoeff() >= 0.0 && size.maxCoeff() <= 100.0))
      throw InputError("", 0, "the camera path must fit in a box of at most 100 m");
  }
}

namespace {

constexpr double kClearance = 0.9;  // metres between the camera's free region and any object

// What each surface's texture looks like, plus (for walls) which user photo replaces it.
struct SurfacePlan {
  TextureStyle style;
  int photo = -1;
};

class SceneBuilder {
 public:
  explicit SceneBuilder(Scene::Impl* s) : s_(s) {}

  // Adds a rectangle spanned by full-length edges u, v from `origin`; flips u if needed so the
  // normal u × v agrees with `desired_normal`.
  int AddRect(Vec3 origin, Vec3 u, const Vec3& v, const Vec3& desired_normal, bool two_sided,
              const TextureStyle& style) {
    if (u.cross(v).dot(desired_normal) < 0) {
      origin += u;
      u = -u;
    }
    SceneSurface f;
    f.origin_w = origin;
    f.size_u_m = u.norm();
    f.size_v_m = v.norm();
    f.u_w = u / f.size_u_m;
    f.v_w = v / f.size_v_m;
    f.normal_w = f.u_w.cross(f.v_w).normalized();
    f.two_sided = two_sided;
    f.texture = static_cast<int>(s_->surfaces.size());
    s_->surfaces.push_back(f);
    plans.push_back({style, -1});
    return f.texture;
  }

  // The room's six inward faces, in the order x_min, x_max, y_min (ceiling), y_max (floor),
  // z_min, z_max (the cast relies on it: surface index = 2 · axis + (exit on the max side)).
  void AddRoom(const Vec3& mn, const Vec3& mx, Rng* rng) {
    const Vec3 L = mx - mn;
    const Vec3 ex(L.x(), 0, 0), ey(0, L.y(), 0), ez(0, 0, L.z());
    auto wall = [&] {
      TextureStyle st;
      st.mean = rng->Uniform(115, 150);
      st.contrast = rng->Uniform(0.8, 1.1);
      st.plain_patches = rng->UniformInt(1, 2);
      return st;
    };
    TextureStyle ceiling;
    ceiling.mean = 185;
    ceiling.contrast = 0.3;
    TextureStyle floor;
    floor.mean = 105;
    floor.contrast = 0.9;
    AddRect(mn, ez, ey, {1, 0, 0}, false, wall());
    AddRect({mx.x(), mn.y(), mn.z()}, ez, ey, {-1, 0, 0}, false, wall());
    AddRect(mn, ex, ez, {0, 1, 0}, false, ceiling);
    AddRect({mn.x(), mx.y(), mn.z()}, ex, ez, {0, -1, 0}, false, floor);
    AddRect(mn, ex, ey, {0, 0, 1}, false, wall());
    AddRect({mn.x(), mn.y(), mx.z()}, ex, ey, {0, 0, -1}, false, wall());
  }

  void AddBox(const Mat3& R_w_b, const Vec3& c, const Vec3& h, Rng* rng) {
    SceneBox b;
    b.R_w_b = R_w_b;
    b.center_w = c;
    b.half_extent_m = h;
    b.first_surface = static_cast<int>(s_->surfaces.size());
    TextureStyle st;
    st.mean = rng->Uniform(80, 175);
    st.contrast = rng->Uniform(0.6, 1.2);
    const bool plain_box = rng->Uniform() < 0.15;
    for (int axis = 0; axis < 3; ++axis) {
      const int a1 = (axis + 1) % 3, a2 = (axis + 2) % 3;
      // v: the in-face axis closest to the world vertical (so textures stand upright).
      const bool a1_vertical = std::abs(R_w_b(1, a1)) >= std::abs(R_w_b(1, a2));
      const int av = a1_vertical ? a1 : a2, au = a1_vertical ? a2 : a1;
      const Vec3 u = R_w_b.col(au) * (2 * h[au]), v = R_w_b.col(av) * (2 * h[av]);
      for (int side = 0; side < 2; ++side) {
        const Vec3 n = R_w_b.col(axis) * (side == 0 ? -1.0 : 1.0);
        const Vec3 fc = c + n * h[axis];
        TextureStyle fs = st;
        fs.low_texture = plain_box && axis != 1;
        AddRect(fc - 0.5 * u - 0.5 * v, u, v, n, false, fs);
      }
    }
    s_->boxes.push_back(b);
    s_->R_b_w.push_back(R_w_b.transpose());
    s_->box_radius.push_back(h.norm() * (1.0 + 1e-9));
  }

  void AddPanel(const Vec3& center, const Vec3& u, const Vec3& v, const TextureStyle& st) {
    s_->panels.push_back(AddRect(center - 0.5 * u - 0.5 * v, u, v, u.cross(v), true, st));
  }

  std::vector<SurfacePlan> plans;

 private:
  Scene::Impl* s_;
};

Mat3 RotY(double a) {
  Mat3 r;
  r << std::cos(a), 0, std::sin(a), 0, 1, 0, -std::sin(a), 0, std::cos(a);
  return r;
}

// Axis-aligned footprint on the floor plane (x, z) of an object.
struct Footprint {
  double x0, x1, z0, z1;
  bool Overlaps(const Footprint& o, double gap) const {
    return x0 < o.x1 + gap && o.x0 < x1 + gap && z0 < o.z1 + gap && o.z0 < z1 + gap;
  }
};

Footprint BoxFootprint(const Vec3& c, const Vec3& h, double yaw) {
  const double ex = h.x() * std::abs(std::cos(yaw)) + h.z() * std::abs(std::sin(yaw));
  const double ez = h.x() * std::abs(std::sin(yaw)) + h.z() * std::abs(std::cos(yaw));
  return {c.x() - ex, c.x() + ex, c.z() - ez, c.z() + ez};
}

struct LayoutParams {
  Vec3 room_min, room_max, free_min, free_max;
  int boxes, stacks, columns, panels;
  double panel_y_lo = -0.6, panel_y_hi = 0.2;  // range of the panels' centre heights
};

// A room around a camera path: walls 2 m beyond it horizontally, the ceiling 1.25 m above and
// the floor 1.15 m below (as the presets' room around their free region), furnished as densely
// as the presets' room (6 boxes and 3 panels on ~20 m² of floor outside the clearance).
LayoutParams AroundPath(const Vec3& path_min, const Vec3& path_max) {
  const Vec3 margin(0.05, 0.05, 0.05);
  LayoutParams p;
  p.free_min = path_min - margin;
  p.free_max = path_max + margin;
  p.room_min = p.free_min - Vec3(2.0, 1.25, 2.0);
  p.room_max = p.free_max + Vec3(2.0, 1.15, 2.0);
  const Vec3 room = p.room_max - p.room_min, keep = p.free_max - p.free_min;
  const double ring_m2 =
      room.x() * room.z() - (keep.x() + 2 * kClearance) * (keep.z() + 2 * kClearance);
  p.boxes = std::clamp(static_cast<int>(std::lround(6.0 * ring_m2 / 20.0)), 4, 20);
  p.stacks = p.boxes / 3;
  p.columns = 0;
  p.panels = std::clamp(static_cast<int>(std::lround(3.0 * ring_m2 / 20.0)), 2, 8);
  p.panel_y_lo = p.free_min.y() - 0.25;
  p.panel_y_hi = p.free_max.y() - 0.05;
  return p;
}

// Where furniture may go: inside the room, off the camera's free region (plus clearance), and
// apart from what is already placed.
struct FloorPlan {
  const LayoutParams& p;
  Footprint keep_out;
  double floor_y, room_h;
  std::vector<Footprint> taken;

  explicit FloorPlan(const LayoutParams& params)
      : p(params),
        keep_out{p.free_min.x() - kClearance, p.free_max.x() + kClearance,
                 p.free_min.z() - kClearance, p.free_max.z() + kClearance},
        floor_y(p.room_max.y()),
        room_h(p.room_max.y() - p.room_min.y()) {}

  bool InsideRoom(const Footprint& f) const {
    return f.x0 > p.room_min.x() + 0.02 && f.x1 < p.room_max.x() - 0.02 &&
           f.z0 > p.room_min.z() + 0.02 && f.z1 < p.room_max.z() - 0.02;
  }
  // Takes f when it is in the room, clear of the free region and `gap` from every taken one.
  bool Take(const Footprint& f, double gap) {
    if (!InsideRoom(f) || f.Overlaps(keep_out, 0.0)) return false;
    bool free = true;
    for (const Footprint& t : taken) free = free && !f.Overlaps(t, gap);
    if (!free) return false;
    taken.push_back(f);
    return true;
  }
};

struct PlacedBox {
  Vec3 c, h;
  double yaw;
};

// Boxes standing on the floor, then the columns (floor to near the ceiling).
std::vector<PlacedBox> PlaceFloorBoxes(FloorPlan* plan, Rng* rng_ptr, SceneBuilder* b) {
  const LayoutParams& p = plan->p;
  Rng& rng = *rng_ptr;
  std::vector<PlacedBox> placed;
  const int floor_boxes = p.boxes + p.columns;
  for (int i = 0; i < floor_boxes; ++i) {
    const bool column = i >= p.boxes;
    for (int attempt = 0; attempt < 400; ++attempt) {
      Vec3 h(rng.Uniform(0.18, 0.45), rng.Uniform(0.15, 0.55), rng.Uniform(0.18, 0.45));
      if (column) {
        h.x() = h.z() = rng.Uniform(0.15, 0.3);
        h.y() = 0.5 * plan->room_h * rng.Uniform(0.75, 0.95);
      }
      const double yaw = rng.Uniform() < 0.4 ? 0.0 : rng.Uniform(-0.6, 0.6);
      const Vec3 c(rng.Uniform(p.room_min.x(), p.room_max.x()), plan->floor_y - h.y(),
                   rng.Uniform(p.room_min.z(), p.room_max.z()));
      if (!plan->Take(BoxFootprint(c, h, yaw), 0.12)) continue;
      placed.push_back({c, h, yaw});
      b->AddBox(RotY(yaw), c, h, &rng);
      break;
    }
  }
  return placed;
}

// Stacks: a smaller box on top of a floor box (more depth edges and occlusions).
void PlaceStacks(const FloorPlan& plan, const std::vector<PlacedBox>& placed, Rng* rng_ptr,
                 SceneBuilder* b) {
  Rng& rng = *rng_ptr;
  for (int i = 0; i < plan.p.stacks && i < static_cast<int>(placed.size()); ++i) {
    const PlacedBox& base = placed[i];
    if (base.h.y() > 0.4) continue;
    const Vec3 h(base.h.x() * rng.Uniform(0.5, 0.8), rng.Uniform(0.1, 0.3),
                 base.h.z() * rng.Uniform(0.5, 0.8));
    const double yaw = base.yaw + rng.Uniform(-0.3, 0.3);
    const Vec3 c(base.c.x(), base.c.y() - base.h.y() - h.y(), base.c.z());
    if (BoxFootprint(c, h, yaw).Overlaps(plan.keep_out, 0.0)) continue;
    b->AddBox(RotY(yaw), c, h, &rng);
  }
}

// Panels: boards standing between the free region and the walls, facing the room's centre.
void PlacePanels(FloorPlan* plan, Rng* rng_ptr, SceneBuilder* b) {
  const LayoutParams& p = plan->p;
  Rng& rng = *rng_ptr;
  for (int i = 0; i < p.panels; ++i) {
    for (int attempt = 0; attempt < 400; ++attempt) {
      const double w = rng.Uniform(0.6, 1.2), hgt = rng.Uniform(0.5, 1.0);
      const Vec3 c(
          rng.Uniform(p.room_min.x(), p.room_max.x()),
          rng.Uniform(p.panel_y_lo, std::min(p.panel_y_hi, plan->floor_y - 0.5 * hgt - 0.05)),
          rng.Uniform(p.room_min.z(), p.room_max.z()));
      // Facing the centre, ±20°.
      const double facing = std::atan2(-c.x(), -c.z()) + rng.Uniform(-0.35, 0.35);
      const Vec3 u = Vec3(std::cos(facing), 0, -std::sin(facing)) * w;
      const Vec3 v(0, hgt, 0);
      const Footprint f{c.x() - 0.5 * std::abs(u.x()), c.x() + 0.5 * std::abs(u.x()),
                        c.z() - 0.5 * std::abs(u.z()), c.z() + 0.5 * std::abs(u.z())};
      if (!plan->Take(f, 0.1)) continue;
      TextureStyle st;
      st.mean = rng.Uniform(100, 170);
      st.contrast = rng.Uniform(0.8, 1.2);
      st.low_texture = i == 1;  // one whiteboard-like panel
      b->AddPanel(c, u, v, st);
      break;
    }
  }
}

void BuildLayout(const LayoutParams& p, uint64_t seed, Scene::Impl* s,
                 std::vector<SurfacePlan>* plans) {
  Rng rng(HashWords(seed, 0x5ce9e));
  SceneBuilder b(s);
  s->bounds = {p.room_min, p.room_max, p.free_min, p.free_max};
  b.AddRoom(p.room_min, p.room_max, &rng);
  FloorPlan plan(p);
  const std::vector<PlacedBox> placed = PlaceFloorBoxes(&plan, &rng, &b);
  PlaceStacks(plan, placed, &rng, &b);
  PlacePanels(&plan, &rng, &b);
  *plans = std::move(b.plans);
}

std::vector<MipTexture> LoadPhotos(const std::vector<std::string>& files) {
  std::vector<MipTexture> photos;
  for (const std::string& f : files) {
    LoadedImage img = LoadImageGrey(f);
    if (img.grey.width() < 8 || img.grey.height() < 8)
      throw InputError(f, 0, "texture image must be at least 8×8 pixels");
    photos.emplace_back(std::move(img.grey));
  }
  return photos;
}

// Resamples a user photo to cover a `width`×`height` texture (keeping its aspect, centre crop).
ImageF CoverWithPhoto(const MipTexture& photo, int width, int height) {
  const double s = std::max(static_cast<double>(width) / photo.width(),
                            static_cast<double>(height) / photo.height());
  ImageF out(width, height);
  const float footprint = static_cast<float>(1.0 / s);
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      const double px = (x + 0.5 - 0.5 * width) / s + 0.5 * photo.width() - 0.5;
      const double py = (y + 0.5 - 0.5 * height) / s + 0.5 * photo.height() - 0.5;
      out(x, y) = photo.Sample(static_cast<float>(px), static_cast<float>(py), footprint);
    }
  }
  return out;
}

}  // namespace

Scene Scene::Build(const SceneOptions& options) {
  options.Check();
  auto impl = std::make_shared<Impl>();
  impl->texels_per_m = options.texels_per_m;
  std::vector<SurfacePlan> plans;
  LayoutParams p;
  if (options.layout == SceneLayout::kRoom) {
    p = {{-3.0, -1.6, -2.75}, {3.0, 1.4, 2.75}, {-1.0, -0.35, -0.8}, {1.0, 0.25, 0.8}, 6, 2, 0, 3};
  } else if (options.layout == SceneLayout::kBoxes) {
    p = {{-3.5, -1.8, -3.0}, {3.5, 1.4, 3.0}, {-0.8, -0.35, -0.6}, {0.8, 0.25, 0.6}, 12, 4, 3, 4};
  } else {
    p = AroundPath(options.path_min_w, options.path_max_w);
  }
  BuildLayout(p, options.seed, impl.get(), &plans);

  const std::vector<MipTexture> photos = LoadPhotos(options.texture_files);
  if (!photos.empty()) {
    const int walls[4] = {0, 1, 4, 5};
    for (int i = 0; i < 4; ++i) plans[walls[i]].photo = i % static_cast<int>(photos.size());
  }
  std::vector<MipTexture> mosaic_photos;
  if (options.textures == TextureSource::kPhotos) mosaic_photos = LoadPhotos(options.photo_files);

  // Textures are independent per surface: generate them in parallel, each from its own seed
  // (the result does not depend on the thread count).
  const int n = static_cast<int>(impl->surfaces.size());
  impl->textures.resize(n);
  std::atomic<int> next{0};
  auto work = [&] {
    for (int i = next++; i < n; i = next++) {
      const SceneSurface& s = impl->surfaces[i];
      const int w = std::max(2, static_cast<int>(std::ceil(s.size_u_m * options.texels_per_m)) + 1);
      const int h = std::max(2, static_cast<int>(std::ceil(s.size_v_m * options.texels_per_m)) + 1);
      const uint64_t seed = HashWords(options.seed, 0x7e47u, i);
      ImageF img;
      if (plans[i].photo >= 0) {
        img = CoverWithPhoto(photos[plans[i].photo], w, h);
      } else if (!mosaic_photos.empty() && !plans[i].style.low_texture) {
        img = PhotoMosaic(w, h, options.texels_per_m, seed, mosaic_photos, plans[i].style);
      } else {
        img = GenerateTexture(w, h, options.texels_per_m, seed, plans[i].style);
      }
      impl->textures[i] = MipTexture(std::move(img));
    }
  };
  int threads = options.num_threads > 0 ? options.num_threads
                                        : static_cast<int>(std::thread::hardware_concurrency());
  threads = std::clamp(threads, 1, n);
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(work);
  work();
  for (std::thread& t : pool) t.join();

  Scene scene;
  scene.impl = std::move(impl);
  return scene;
}

void RowCaster::Reset(const Scene::Impl& scene, const Vec3& o, const Vec3& D0, const Vec3& Dx) {
  s_ = &scene;
  o_ = o;
  d0_ = D0;
  dx_ = Dx;
  const Vec3& mn = scene.bounds.room_min_w;
  const Vec3& mx = scene.bounds.room_max_w;
  inside_ = o.x() > mn.x() && o.y() > mn.y() && o.z() > mn.z() && o.x() < mx.x() &&
            o.y() < mx.y() && o.z() < mx.z();
  boxes_.resize(scene.boxes.size());
  for (size_t i = 0; i < scene.boxes.size(); ++i) {
    const SceneBox& b = scene.boxes[i];
    BoxRow& r = boxes_[i];
    const Vec3 oc = b.center_w - o;
    r.ob = scene.R_b_w[i] * (-oc);
    r.db0 = scene.R_b_w[i] * D0;
    r.dbx = scene.R_b_w[i] * Dx;
    r.ocxd0 = oc.cross(D0);
    r.ocxdx = oc.cross(Dx);
    r.ocd0 = oc.dot(D0);
    r.ocdx = oc.dot(Dx);
    r.r2 = scene.box_radius[i] * scene.box_radius[i];
  }
  panels_.resize(scene.panels.size());
  for (size_t i = 0; i < scene.panels.size(); ++i) {
    const SceneSurface& f = scene.surfaces[scene.panels[i]];
    panels_[i] = {f.normal_w.dot(f.origin_w - o), f.normal_w.dot(D0), f.normal_w.dot(Dx)};
  }
}

bool RowCaster::Cast(double x, double footprint_per_t, SceneHit* hit) const {
  if (!inside_) return false;
  constexpr double kInf = std::numeric_limits<double>::infinity();
  const Vec3 d = d0_ + x * dx_;
  const double d2 = d.squaredNorm();
  const Vec3& mn = s_->bounds.room_min_w;
  const Vec3& mx = s_->bounds.room_max_w;
  double best = kInf;
  int surface = -1;
  // The room's inside: the ray leaves through the nearest of its exit planes.
  for (int a = 0; a < 3; ++a) {
    if (d[a] == 0.0) continue;
    const double t = ((d[a] > 0 ? mx[a] : mn[a]) - o_[a]) / d[a];
    if (t < best) {
      best = t;
      surface = 2 * a + (d[a] > 0 ? 1 : 0);
    }
  }
  // Boxes: bounding-sphere rejection, then the slab test in the box frame; the entering face is
  // the axis of the latest entry.
  for (size_t i = 0; i < boxes_.size(); ++i) {
    const BoxRow& r = boxes_[i];
    const double ocd = r.ocd0 + x * r.ocdx;
    const double r2d2 = r.r2 * d2;
    if (ocd < 0 && ocd * ocd > r2d2) continue;                   // sphere behind the camera
    if ((r.ocxd0 + x * r.ocxdx).squaredNorm() > r2d2) continue;  // ray passes beside it
    const Vec3 db = r.db0 + x * r.dbx;
    const Vec3& h = s_->boxes[i].half_extent_m;
    double t_near = -kInf, t_far = kInf;
    int axis = -1;
    bool miss = false;
    for (int a = 0; a < 3; ++a) {
      if (std::abs(db[a]) < 1e-15) {
        if (r.ob[a] < -h[a] || r.ob[a] > h[a]) miss = true;
        continue;
      }
      const double inv = 1.0 / db[a];
      double t0 = (-h[a] - r.ob[a]) * inv, t1 = (h[a] - r.ob[a]) * inv;
      if (t0 > t1) std::swap(t0, t1);
      if (t0 > t_near) {
        t_near = t0;
        axis = a;
      }
      t_far = std::min(t_far, t1);
    }
    if (miss || axis < 0 || t_near > t_far || t_near <= 1e-9 || t_near >= best) continue;
    best = t_near;
    surface = s_->boxes[i].first_surface + 2 * axis + (db[axis] > 0 ? 0 : 1);
  }
  // Panels: two-sided bounded rectangles.
  for (size_t i = 0; i < panels_.size(); ++i) {
    const double denom = panels_[i].nd0 + x * panels_[i].ndx;
    if (std::abs(denom) < 1e-12) continue;
    const double t = panels_[i].num / denom;
    if (t <= 1e-9 || t >= best) continue;
    const SceneSurface& f = s_->surfaces[s_->panels[i]];
    const Vec3 rel = o_ + t * d - f.origin_w;
    const double a = rel.dot(f.u_w), c = rel.dot(f.v_w);
    if (a < 0 || a > f.size_u_m || c < 0 || c > f.size_v_m) continue;
    best = t;
    surface = s_->panels[i];
  }
  if (surface < 0 || !(best < kInf)) return false;
  const SceneSurface& f = s_->surfaces[surface];
  const Vec3 rel = o_ + best * d - f.origin_w;
  const double cos_incidence = std::max(std::abs(d.dot(f.normal_w)) / std::sqrt(d2), 0.2);
  const double footprint_texels = footprint_per_t * best * s_->texels_per_m / cos_incidence;
  hit->distance = best;
  hit->surface = surface;
  hit->intensity = s_->textures[f.texture].Sample(
      static_cast<float>(rel.dot(f.u_w) * s_->texels_per_m),
      static_cast<float>(rel.dot(f.v_w) * s_->texels_per_m), static_cast<float>(footprint_texels));
  return true;
}

bool Scene::CastHit(const Vec3& origin_w, const Vec3& dir_w_unit, double footprint_m,
                    SceneHit* hit) const {
  RSSLAM_CHECK(impl != nullptr);
  return RowCaster(*impl, origin_w, dir_w_unit, Vec3::Zero()).Cast(0.0, footprint_m, hit);
}

bool Scene::Cast(const Vec3& origin_w, const Vec3& dir_w_unit, double footprint_m, double* distance,
                 float* intensity) const {
  SceneHit hit;
  if (!CastHit(origin_w, dir_w_unit, footprint_m, &hit)) return false;
  *distance = hit.distance;
  *intensity = hit.intensity;
  return true;
}

const std::vector<SceneSurface>& Scene::Surfaces() const { return impl->surfaces; }
const std::vector<SceneBox>& Scene::Boxes() const { return impl->boxes; }
const SceneBounds& Scene::Bounds() const { return impl->bounds; }

bool Scene::IsFree(const Vec3& p, double margin_m) const {
  const SceneBounds& b = impl->bounds;
  for (int a = 0; a < 3; ++a) {
    if (p[a] < b.room_min_w[a] + margin_m || p[a] > b.room_max_w[a] - margin_m) return false;
  }
  for (size_t i = 0; i < impl->boxes.size(); ++i) {
    const SceneBox& box = impl->boxes[i];
    const Vec3 pb = impl->R_b_w[i] * (p - box.center_w);
    // Euclidean distance from the box (0 inside).
    if ((pb.cwiseAbs() - box.half_extent_m).cwiseMax(0.0).norm() <= margin_m) return false;
  }
  return true;
}

}  // namespace rsslam::sim
