// Undistortion of a camera's images to a pinhole output camera (the camera every algorithm
// works in), as LSD-SLAM and DSO do before tracking.
//
// The output camera is chosen by an UndistortOutput: `kCrop` (the largest axis-aligned
// rectangle of the normalised plane whose every output pixel sees the input image), `kFull`
// (the whole input image visible, invalid corners allowed), `kKeepK` (the input's fx fy cx cy,
// rescaled to the output size: only the distortion is removed) or `kExplicit` (given pixels).
// The remap table is computed once; Undistort samples the input bilinearly. Output pixels
// whose ray lands outside the input image (pixel centres [0, w-1] × [0, h-1]) get
// Options::invalid_value and 0 in valid_mask().
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "rsslam/camera/camera_model.h"
#include "rsslam/camera/pinhole.h"
#include "rsslam/image/image.h"

namespace rsslam {

struct UndistortOutput {
  enum class Mode { kKeepK, kCrop, kFull, kExplicit };
  Mode mode = Mode::kKeepK;
  int width = 0, height = 0;              // output size; 0 = the input size
  double fx = 0, fy = 0, cx = 0, cy = 0;  // kExplicit only: pixels, (0, 0) = first pixel centre
};

// The pinhole output camera for `input` under `output` (see the file comment). Pixel edges
// are what crop/full fit: output pixel u covers [u − 0.5, u + 0.5], so the output image
// [−0.5, W − 0.5] spans the chosen rectangle of the normalised plane exactly.
// std::nullopt when no usable pinhole camera exists (no border pixel of the input unprojects,
// the crop rectangle collapses, or the resulting K is degenerate) — possible only for absurd
// calibrations, which callers report as bad input.
std::optional<PinholeCamera> ComputeOutputCamera(const CameraModel& input,
                                                 const UndistortOutput& output);

class Undistorter {
 public:
  struct Options {
    float invalid_value = 0.0f;  // written where the output pixel does not see the input
    std::string Check() const { return ""; }
  };

  Undistorter(std::shared_ptr<const CameraModel> input, const PinholeCamera& output,
              const Options& options);
  Undistorter(std::shared_ptr<const CameraModel> input, const PinholeCamera& output)
      : Undistorter(std::move(input), output, Options()) {}

  const CameraModel& input() const { return *input_; }
  const PinholeCamera& output() const { return output_; }
  // True when input and output are the same pinhole camera (Undistort copies).
  bool is_identity() const { return identity_; }

  // `in` must have the input camera's size; `out` is resized to the output size.
  void Undistort(const ImageF& in, ImageF* out) const;
  ImageF Undistort(const ImageF& in) const;

  // 1 where the output pixel sees the input image, else 0 (the same for every frame).
  const ImageF& valid_mask() const { return valid_mask_; }
  double valid_fraction() const { return valid_fraction_; }
  // Input position sampled by output pixel (x, y); meaningful only where valid.
  Vec2 InputPosition(int x, int y) const;

 private:
  std::shared_ptr<const CameraModel> input_;
  PinholeCamera output_;
  Options options_;
  bool identity_ = false;
  // Per output pixel: input top-left index (−1 = invalid) and bilinear fractions.
  std::vector<int32_t> index_;
  std::vector<float> frac_x_, frac_y_;
  std::vector<float> map_x_, map_y_;
  ImageF valid_mask_;
  double valid_fraction_ = 0.0;
};

}  // namespace rsslam
