#include "rsslam/eval/hedborg.h"

#include <gtest/gtest.h>

#include <cmath>

namespace rsslam::eval {
namespace {

TEST(Heron, KnownTriangles) {
  EXPECT_DOUBLE_EQ(TriangleArea(3, 4, 5), 6.0);
  EXPECT_DOUBLE_EQ(TriangleArea(5, 3, 4), 6.0);  // order of sides does not matter
  EXPECT_NEAR(TriangleArea(2, 2, 2), std::sqrt(3.0), 1e-15);
  EXPECT_NEAR(TriangleArea(Vec3(0, 0, 0), Vec3(2, 0, 0), Vec3(0, 0, 3)), 3.0, 1e-15);
}

TEST(Heron, DegenerateTrianglesHaveZeroArea) {
  EXPECT_EQ(TriangleArea(1, 2, 3), 0.0);  // flat
  EXPECT_EQ(TriangleArea(0, 0, 0), 0.0);  // a point
  EXPECT_EQ(TriangleArea(5, 5, 0), 0.0);  // two coincident corners
  EXPECT_EQ(TriangleArea(Vec3(0, 0, 0), Vec3(1, 1, 1), Vec3(3, 3, 3)), 0.0);
  // Rounding may break the triangle inequality slightly: still 0, never NaN.
  EXPECT_EQ(TriangleArea(1.0, 2.0, 3.0 + 1e-16 * 3), 0.0);
  EXPECT_FALSE(std::isnan(TriangleArea(1.0, 2.0 * (1 + 1e-16), 1.0)));
}

TEST(Heron, NeedleTrianglesStayAccurate) {
  // Kahan's needle: exact area for these doubles 10.000000077021038 (computed with exact rational
  // arithmetic); the textbook formula gives 9.9999998096 here.
  EXPECT_NEAR(TriangleArea(100000.0, 99999.99979, 0.00029), 10.000000077021038, 1e-13 * 10);
  // a = b = 1e8, c = 1e-4: exact 5000.00000000000024; textbook Heron is off by 1.3e-4 relative.
  EXPECT_NEAR(TriangleArea(1e8, 1e8, 1e-4), 5000.0, 1e-12 * 5000);
}

std::vector<Vec3> Straight(int n, const Vec3& offset) {
  std::vector<Vec3> p;
  for (int k = 0; k < n; ++k) p.push_back(Vec3(0.5 * k, 0, 0) + offset);
  return p;
}

TEST(Hedborg, ZeroForIdenticalTrajectories) {
  std::vector<Vec3> ref;
  for (int k = 0; k < 50; ++k) ref.push_back(Vec3(std::cos(0.1 * k), std::sin(0.2 * k), 0.01 * k));
  const HedborgError e = ComputeHedborgError(ref, ref);
  EXPECT_EQ(e.area_m2, 0.0);
  EXPECT_GT(e.ref_length_m, 1.0);
}

TEST(Hedborg, LinearInAConstantSidewaysOffset) {
  const std::vector<Vec3> ref = Straight(21, Vec3::Zero());  // 10 m
  const HedborgError e1 = ComputeHedborgError(ref, Straight(21, Vec3(0, 0.1, 0)));
  const HedborgError e3 = ComputeHedborgError(ref, Straight(21, Vec3(0, 0.3, 0)));
  // Two triangles of area d·h/2 per step: ε = d · L.
  EXPECT_NEAR(e1.area_m2, 0.1 * 10.0, 1e-12);
  EXPECT_NEAR(e3.area_m2, 3.0 * e1.area_m2, 1e-12);
  EXPECT_NEAR(e1.ref_length_m, 10.0, 1e-12);
  EXPECT_NEAR(e1.per_length_m, 0.1, 1e-13);
  EXPECT_NEAR(e3.per_length_m, 0.3, 1e-13);
}

}  // namespace
}  // namespace rsslam::eval
