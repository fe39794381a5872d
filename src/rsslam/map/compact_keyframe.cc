#include "rsslam/map/compact_keyframe.h"

#include <cmath>
#include <cstring>
#include <stdexcept>

namespace rsslam {
namespace {

// Any bit set, so that -0.0 and NaN payloads are kept too.
bool NonZero(float v) {
  uint32_t bits;
  std::memcpy(&bits, &v, sizeof(bits));
  return bits != 0;
}

bool PixelHasState(const DepthMap& d, size_t i) {
  return d.valid[i] || d.validity[i] || d.blacklist[i] || d.stereo_skip[i] ||
         NonZero(d.idepth[i]) || NonZero(d.idepth_var[i]) || NonZero(d.idepth_smoothed[i]);
}

bool WholeGreyLevels(const ImageF& im) {
  for (int y = 0; y < im.height(); ++y) {
    const float* r = im.row(y);
    for (int x = 0; x < im.width(); ++x) {
      if (!(r[x] >= 0.0f && r[x] <= 255.0f && r[x] == std::floor(r[x]))) return false;
    }
  }
  return true;
}

template <class T>
size_t Bytes(const std::vector<T>& v) {
  return v.capacity() * sizeof(T);
}

constexpr uint32_t kMagic = 0x464b5352;  // "RSKF", and the format's version below
constexpr uint32_t kVersion = 1;

template <class T>
void Put(const std::vector<T>& v, std::vector<uint8_t>* out) {
  const auto* p = reinterpret_cast<const uint8_t*>(v.data());
  out->insert(out->end(), p, p + v.size() * sizeof(T));
}

template <class T>
void PutValue(T value, std::vector<uint8_t>* out) {
  const auto* p = reinterpret_cast<const uint8_t*>(&value);
  out->insert(out->end(), p, p + sizeof(T));
}

// Reads what Serialize wrote, in the same order, checking every length against the bytes left.
class ByteReader {
 public:
  explicit ByteReader(const std::vector<uint8_t>& bytes) : bytes_(bytes) {}
  template <class T>
  void Take(size_t count, std::vector<T>* v) {
    if (count > (bytes_.size() - at_) / sizeof(T)) {
      throw std::runtime_error("compact keyframe: the bytes end early");
    }
    v->resize(count);
    std::memcpy(v->data(), bytes_.data() + at_, count * sizeof(T));
    at_ += count * sizeof(T);
  }
  template <class T>
  T Value() {
    if (sizeof(T) > bytes_.size() - at_) {
      throw std::runtime_error("compact keyframe: the bytes end early");
    }
    T value;
    std::memcpy(&value, bytes_.data() + at_, sizeof(T));
    at_ += sizeof(T);
    return value;
  }
  bool AtEnd() const { return at_ == bytes_.size(); }

 private:
  const std::vector<uint8_t>& bytes_;
  size_t at_ = 0;
};

}  // namespace

std::vector<uint8_t> CompactKeyframe::Serialize() const {
  std::vector<uint8_t> out;
  out.reserve(MemoryBytes() + 64);
  for (uint32_t v : {kMagic, kVersion}) PutValue(v, &out);
  for (int32_t v : {width, height, num_levels, int32_t{image_8bit}}) PutValue(v, &out);
  PutValue(static_cast<uint64_t>(num_states()), &out);
  Put(has_state, &out);
  for (const auto* v : {&idepth, &idepth_var, &idepth_smoothed}) Put(*v, &out);
  for (const auto* v : {&valid, &validity, &stereo_skip}) Put(*v, &out);
  Put(blacklist, &out);
  image_8bit ? Put(image8, &out) : Put(image_f, &out);
  return out;
}

CompactKeyframe CompactKeyframe::Parse(const std::vector<uint8_t>& bytes) {
  ByteReader in(bytes);
  if (in.Value<uint32_t>() != kMagic || in.Value<uint32_t>() != kVersion) {
    throw std::runtime_error("compact keyframe: not written by this version");
  }
  CompactKeyframe c;
  c.width = in.Value<int32_t>();
  c.height = in.Value<int32_t>();
  c.num_levels = in.Value<int32_t>();
  c.image_8bit = in.Value<int32_t>() != 0;
  const uint64_t states = in.Value<uint64_t>();
  if (c.width < 0 || c.height < 0) throw std::runtime_error("compact keyframe: a negative size");
  const size_t n = static_cast<size_t>(c.width) * c.height;
  in.Take((n + 63) / 64, &c.has_state);
  for (auto* v : {&c.idepth, &c.idepth_var, &c.idepth_smoothed}) in.Take(states, v);
  for (auto* v : {&c.valid, &c.validity, &c.stereo_skip}) in.Take(states, v);
  in.Take(states, &c.blacklist);
  const size_t pixels = c.num_levels > 0 ? n : 0;
  c.image_8bit ? in.Take(pixels, &c.image8) : in.Take(pixels, &c.image_f);
  if (!in.AtEnd()) throw std::runtime_error("compact keyframe: bytes left over");
  return c;
}

size_t CompactKeyframe::MemoryBytes() const {
  return Bytes(has_state) + Bytes(idepth) + Bytes(idepth_var) + Bytes(idepth_smoothed) +
         Bytes(valid) + Bytes(validity) + Bytes(stereo_skip) + Bytes(blacklist) + Bytes(image8) +
         Bytes(image_f);
}

CompactKeyframe CompactKeyframe::From(const Keyframe& kf) {
  CompactKeyframe c;
  const DepthMap& d = kf.depth;
  c.width = d.width;
  c.height = d.height;
  c.num_levels = kf.frame.num_levels();
  const size_t n = d.size();
  c.has_state.assign((n + 63) / 64, 0);
  for (size_t i = 0; i < n; ++i) {
    if (!PixelHasState(d, i)) continue;
    c.has_state[i >> 6] |= uint64_t{1} << (i & 63);
    c.idepth.push_back(d.idepth[i]);
    c.idepth_var.push_back(d.idepth_var[i]);
    c.idepth_smoothed.push_back(d.idepth_smoothed[i]);
    c.valid.push_back(d.valid[i]);
    c.validity.push_back(d.validity[i]);
    c.blacklist.push_back(d.blacklist[i]);
    c.stereo_skip.push_back(d.stereo_skip[i]);
  }
  for (auto* v : {&c.idepth, &c.idepth_var, &c.idepth_smoothed}) v->shrink_to_fit();
  for (auto* v : {&c.valid, &c.validity, &c.stereo_skip}) v->shrink_to_fit();
  c.blacklist.shrink_to_fit();
  if (c.num_levels == 0) return c;
  const ImageF& im = kf.frame.image(0);
  c.image_8bit = WholeGreyLevels(im);
  (c.image_8bit ? c.image8.reserve(n) : c.image_f.reserve(n));
  for (int y = 0; y < im.height(); ++y) {
    const float* r = im.row(y);
    for (int x = 0; x < im.width(); ++x) {
      if (c.image_8bit) {
        c.image8.push_back(static_cast<uint8_t>(r[x]));
      } else {
        c.image_f.push_back(r[x]);
      }
    }
  }
  return c;
}

void CompactKeyframe::RestoreInto(Keyframe* kf) const {
  DepthMap& d = kf->depth;
  d.Reset(width, height);
  size_t k = 0;
  for (size_t i = 0; i < d.size(); ++i) {
    if (!HasState(i)) continue;
    d.idepth[i] = idepth[k];
    d.idepth_var[i] = idepth_var[k];
    d.idepth_smoothed[i] = idepth_smoothed[k];
    d.valid[i] = valid[k];
    d.validity[i] = validity[k];
    d.blacklist[i] = blacklist[k];
    d.stereo_skip[i] = stereo_skip[k];
    ++k;
  }
  kf->frame.pyramid.levels.clear();
  kf->frame.ReleaseGradients();
  if (num_levels == 0) return;
  ImageF image(width, height);
  for (int y = 0; y < height; ++y) {
    float* r = image.row(y);
    for (int x = 0; x < width; ++x) r[x] = Intensity(static_cast<size_t>(y) * width + x);
  }
  kf->frame.pyramid = ImagePyramid::Build(image, num_levels);
}

}  // namespace rsslam
