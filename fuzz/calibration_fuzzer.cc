// Fuzzes LoadCalibration on every format it detects (camera.txt in its LSD-SLAM and DSO forms,
// Kalibr, OpenCV / ROS YAML, EuRoC sensor.yaml, the project's YAML): any input must load or raise
// InputError. What loads must keep the promises of calibration.h and survive a round trip
// through the project's YAML: a calibration rsslam accepted once it must accept again.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <optional>
#include <string>

#include "fuzz_file.h"
#include "rsslam/io/calibration.h"
#include "rsslam/util/error.h"

namespace {

bool Usable(const rsslam::PinholeCamera& k) {
  return k.width > 0 && k.height > 0 && std::isfinite(k.fx) && std::isfinite(k.fy) &&
         std::isfinite(k.cx) && std::isfinite(k.cy) && k.fx > 0 && k.fy > 0;
}

void CheckPromises(const rsslam::Calibration& c) {
  if (!c.input || !Usable(c.input->pinhole()) || !Usable(c.output)) std::abort();
  if (!c.rolling_shutter.Problem().empty()) std::abort();
  if (c.frame_rate_hz && !(std::isfinite(*c.frame_rate_hz) && *c.frame_rate_hz > 0)) std::abort();
  // A pixel in the middle of the output image must map to a ray and back.
  const rsslam::Vec2 centre(c.output.cx, c.output.cy);
  const rsslam::Vec3 ray = c.output.Unproject(centre);
  if (!ray.allFinite()) std::abort();
  // The input model at the corners and the centre of its image: a pixel either has no ray
  // (outside the model's domain) or a finite one that projects back to a finite pixel.
  const int w = c.input->width(), h = c.input->height();
  for (const rsslam::Vec2& px :
       {rsslam::Vec2(0, 0), rsslam::Vec2(w - 1, 0), rsslam::Vec2(0, h - 1),
        rsslam::Vec2(w - 1, h - 1), rsslam::Vec2(0.5 * (w - 1), 0.5 * (h - 1))}) {
    const std::optional<rsslam::Vec3> r = c.input->Unproject(px);
    if (!r) continue;
    if (!r->allFinite()) std::abort();
    const std::optional<rsslam::Vec2> back = c.input->Project(*r);
    if (back && !back->allFinite()) std::abort();
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = rsslam::fuzz::WriteScratchFile("calibration", data, size);
  rsslam::Calibration c;
  try {
    c = rsslam::LoadCalibration(path);
  } catch (const rsslam::InputError&) {
    return 0;
  }
  CheckPromises(c);
  const std::string again_path =
      rsslam::fuzz::WriteScratchFile("calibration_again.yaml", nullptr, 0);
  rsslam::WriteProjectCalibration(again_path, c);
  // Throws (and so fails the run) if the written file does not load.
  const rsslam::Calibration again = rsslam::LoadCalibration(again_path);
  CheckPromises(again);
  if (again.input->type() != c.input->type() || again.input->width() != c.input->width() ||
      again.input->height() != c.input->height() ||
      again.rolling_shutter.readout_s != c.rolling_shutter.readout_s)
    std::abort();
  return 0;
}
