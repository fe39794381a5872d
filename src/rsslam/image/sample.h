// Bilinear samples of an image at many points at once: the resampling loop of rectification.
#pragma once

#include <cstdint>

#include "rsslam/image/image.h"

namespace rsslam {

// out[k] = image.Bilinear(clamp(x[k], 0, w−1), clamp(y[k], 0, h−1)) for k < n, bit for bit;
// inside[k] (when given) is 1 where (x[k], y[k]) lay in the image before the clamp, else 0.
// Needs an image of at least 2 × 2 pixels and coordinates that are not NaN. `allow_avx2` false
// runs the baseline loop on every CPU (for the tests of both).
void SampleBilinearClamped(const ImageF& image, const float* x, const float* y, int n, float* out,
                           uint8_t* inside, bool allow_avx2 = true);

}  // namespace rsslam
