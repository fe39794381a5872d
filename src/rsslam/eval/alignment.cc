#include "rsslam/eval/alignment.h"

#include <Eigen/Eigenvalues>

#include "rsslam/util/error.h"

namespace rsslam::eval {
namespace {

// Throws if the centred points span less than a plane: the second-largest eigenvalue of their
// scatter is below 1e-12 of the largest (lateral spread below 1e-6 of the extent).
void CheckNotCollinear(const std::vector<Vec3>& centred, const std::string& name) {
  Mat3 scatter = Mat3::Zero();
  for (const Vec3& p : centred) scatter += p * p.transpose();
  const Vec3 ev =
      Eigen::SelfAdjointEigenSolver<Mat3>(scatter, Eigen::EigenvaluesOnly).eigenvalues();
  if (!(ev(2) > 0.0) || ev(1) <= 1e-12 * ev(2)) {
    throw InputError(name, 0,
                     "positions are all on one line (or one point): the rotation aligning the "
                     "trajectories is not determined; use --align none or first");
  }
}

}  // namespace

const char* AlignmentName(AlignmentKind kind) {
  switch (kind) {
    case AlignmentKind::kSim3:
      return "sim3";
    case AlignmentKind::kSE3:
      return "se3";
    case AlignmentKind::kNone:
      return "none";
    case AlignmentKind::kFirstFrame:
      return "first";
  }
  return "?";
}

Sim3 AlignPositionsHorn(const std::vector<Vec3>& est, const std::vector<Vec3>& ref, bool with_scale,
                        const std::string& est_name, const std::string& ref_name) {
  RSSLAM_CHECK(est.size() == ref.size());
  const size_t n = est.size();
  if (n < 3) {
    throw InputError(est_name, 0,
                     "expected at least 3 associated poses to align, found " + std::to_string(n));
  }
  // eq. 3.9: centroids; eq. 3.10: centred sets.
  Vec3 x0 = Vec3::Zero(), y0 = Vec3::Zero();
  for (size_t k = 0; k < n; ++k) {
    x0 += est[k];
    y0 += ref[k];
  }
  x0 /= static_cast<double>(n);
  y0 /= static_cast<double>(n);
  std::vector<Vec3> xc(n), yc(n);
  for (size_t k = 0; k < n; ++k) {
    xc[k] = est[k] - x0;
    yc[k] = ref[k] - y0;
  }
  CheckNotCollinear(xc, est_name);
  CheckNotCollinear(yc, ref_name);

  // Horn's M = Σ x' ȳ'ᵀ and the symmetric 4×4 N whose top eigenvector is the quaternion
  // (w, x, y, z) rotating x' onto ȳ'.
  Mat3 M = Mat3::Zero();
  for (size_t k = 0; k < n; ++k) M += xc[k] * yc[k].transpose();
  const double Sxx = M(0, 0), Sxy = M(0, 1), Sxz = M(0, 2);
  const double Syx = M(1, 0), Syy = M(1, 1), Syz = M(1, 2);
  const double Szx = M(2, 0), Szy = M(2, 1), Szz = M(2, 2);
  Eigen::Matrix4d N;
  N << Sxx + Syy + Szz, Syz - Szy, Szx - Sxz, Sxy - Syx,  //
      Syz - Szy, Sxx - Syy - Szz, Sxy + Syx, Szx + Sxz,   //
      Szx - Sxz, Sxy + Syx, -Sxx + Syy - Szz, Syz + Szy,  //
      Sxy - Syx, Szx + Sxz, Syz + Szy, -Sxx - Syy + Szz;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d> eig(N);
  const Eigen::Vector4d q = eig.eigenvectors().col(3);      // eigenvalues ascending
  const SO3 R(Eigen::Quaterniond(q(0), q(1), q(2), q(3)));  // eq. 3.11

  double s = 1.0;
  if (with_scale) {
    // Least-squares scale for this R (see the header on eq. 3.13).
    double num = 0.0, den = 0.0;
    for (size_t k = 0; k < n; ++k) {
      num += yc[k].dot(R * xc[k]);
      den += xc[k].squaredNorm();
    }
    s = num / den;
    if (!(s > 0.0)) {
      throw InputError(est_name, 0,
                       "alignment gives a non-positive scale: the trajectories do not "
                       "correspond");
    }
  }
  const Vec3 t = y0 - s * (R * x0);  // eq. 3.12 with the scale
  return Sim3(R, s, t);              // eq. 3.14
}

Sim3 AlignTrajectories(AlignmentKind kind, const std::vector<SE3>& est, const std::vector<SE3>& ref,
                       const std::string& est_name, const std::string& ref_name) {
  RSSLAM_CHECK(est.size() == ref.size());
  if (est.empty()) throw InputError(est_name, 0, "no associated poses to align");
  switch (kind) {
    case AlignmentKind::kNone:
      return Sim3();
    case AlignmentKind::kFirstFrame:
      return Sim3(ref.front() * est.front().Inverse());
    case AlignmentKind::kSim3:
    case AlignmentKind::kSE3: {
      std::vector<Vec3> x, y;
      for (size_t k = 0; k < est.size(); ++k) {
        x.push_back(est[k].translation());
        y.push_back(ref[k].translation());
      }
      return AlignPositionsHorn(x, y, kind == AlignmentKind::kSim3, est_name, ref_name);
    }
  }
  throw InternalError("unknown alignment kind");
}

}  // namespace rsslam::eval
