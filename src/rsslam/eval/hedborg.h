// Hedborg et al.'s (2012) geometric trajectory error, thesis eq. 3.16:
//   ε = Σ_{k=1}^{N−1} tri(ȳ_k, x_k, x_{k+1}) + tri(ȳ_k, ȳ_{k+1}, x_{k+1}),
// the area of the band between the reference ȳ and the aligned estimate x, as two triangles per
// step, each by Heron's formula (Fig. 3.3). ε is an area (m²), so it grows with the trajectory's
// length; ε / L_ref (L_ref = Σ |ȳ_{k+1} − ȳ_k|) is a mean distance in metres that compares runs of
// different length: for a straight reference and an estimate offset sideways by d it is d.
#pragma once

#include <vector>

#include "rsslam/geometry/so3.h"

namespace rsslam::eval {

// Heron's area from side lengths in Kahan's stable form: sides sorted a ≥ b ≥ c, then
// A = ¼ √((a + (b + c)) (c − (a − b)) (c + (a − b)) (a + (b − c))), parentheses as written.
// Accurate for needle-like triangles, where the textbook √(s(s−a)(s−b)(s−c)) loses all digits.
// Side lengths that violate the triangle inequality only by rounding give 0.
double TriangleArea(double a, double b, double c);
double TriangleArea(const Vec3& p1, const Vec3& p2, const Vec3& p3);  // tri(p1, p2, p3)

struct HedborgError {
  double area_m2 = 0.0;       // ε of eq. 3.16
  double ref_length_m = 0.0;  // L_ref
  double per_length_m = 0.0;  // ε / L_ref (0 when L_ref is 0)
};

// `ref` and `est_aligned` associated one to one, in order.
HedborgError ComputeHedborgError(const std::vector<Vec3>& ref,
                                 const std::vector<Vec3>& est_aligned);

}  // namespace rsslam::eval
