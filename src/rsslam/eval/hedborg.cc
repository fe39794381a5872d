#include "rsslam/eval/hedborg.h"

#include <algorithm>
#include <cmath>

#include "rsslam/util/error.h"

namespace rsslam::eval {

double TriangleArea(double a, double b, double c) {
  RSSLAM_CHECK(a >= 0 && b >= 0 && c >= 0);
  // Sort so that a ≥ b ≥ c.
  if (a < b) std::swap(a, b);
  if (b < c) std::swap(b, c);
  if (a < b) std::swap(a, b);
  const double f2 = c - (a - b);
  if (f2 <= 0.0) return 0.0;  // flat (a = b + c) up to rounding
  const double product = (a + (b + c)) * f2 * (c + (a - b)) * (a + (b - c));
  return 0.25 * std::sqrt(product);
}

double TriangleArea(const Vec3& p1, const Vec3& p2, const Vec3& p3) {
  return TriangleArea((p1 - p2).norm(), (p2 - p3).norm(), (p3 - p1).norm());
}

HedborgError ComputeHedborgError(const std::vector<Vec3>& ref,
                                 const std::vector<Vec3>& est_aligned) {
  RSSLAM_CHECK(ref.size() == est_aligned.size());
  HedborgError e;
  for (size_t k = 0; k + 1 < ref.size(); ++k) {
    e.area_m2 += TriangleArea(ref[k], est_aligned[k], est_aligned[k + 1]) +
                 TriangleArea(ref[k], ref[k + 1], est_aligned[k + 1]);  // eq. 3.16
    e.ref_length_m += (ref[k + 1] - ref[k]).norm();
  }
  e.per_length_m = e.ref_length_m > 0.0 ? e.area_m2 / e.ref_length_m : 0.0;
  return e;
}

}  // namespace rsslam::eval
