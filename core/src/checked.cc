// Checked entry points for untrusted poses: validate, then hand back a usable pose.
#include <Eigen/Dense>
#include <cmath>
#include <sstream>
#include <string>

#include "se3ba/core/conversions.h"
#include "se3ba/core/errors.h"

namespace se3ba {
namespace {

template <typename Derived>
std::string format_values(const Eigen::MatrixBase<Derived>& m) {
  std::ostringstream os;
  os.precision(17);
  os << "[";
  for (Eigen::Index i = 0; i < m.size(); ++i) os << (i ? " " : "") << m.reshaped()(i);
  os << "]";
  return os.str();
}

template <typename Derived>
void require_finite(const Eigen::MatrixBase<Derived>& m, const char* what) {
  for (Eigen::Index i = 0; i < m.size(); ++i) {
    if (!std::isfinite(m.reshaped()(i))) {
      throw InvalidValueError(std::string(what) + ": entry " + std::to_string(i) +
                              " is not finite: " + format_values(m));
    }
  }
}

}  // namespace

PoseYPR checked_ypr_pose(const PoseYPR& p) {
  require_finite(p, "YPR pose [x y z yaw pitch roll]");
  return p;
}

PoseQuat checked_quat_pose(const PoseQuat& p) {
  require_finite(p, "quaternion pose [x y z qr qx qy qz]");
  const Quat q = p.tail<4>();
  // Scale by the largest entry first so |q| neither overflows (entries near DBL_MAX) nor
  // underflows (subnormal entries): the scaled norm lies in [1, 2].
  const double scale = q.cwiseAbs().maxCoeff();
  if (!(scale > 0.0)) {
    throw InvalidValueError("quaternion pose [x y z qr qx qy qz]: quaternion is zero: " +
                            format_values(p));
  }
  const Quat q_scaled = q / scale;
  PoseQuat out;
  out << p.head<3>(), quat_canonical(Quat(q_scaled / q_scaled.norm()));
  return out;
}

PoseMat checked_pose_matrix(const PoseMat& m, double tol) {
  if (!std::isfinite(tol) || tol < 0.0) {
    throw InvalidValueError("checked_pose_matrix: tolerance must be finite and >= 0, got " +
                            std::to_string(tol));
  }
  require_finite(m, "pose matrix [R | t] (column-major)");
  const Mat3 R = m.block<3, 3>(0, 0);
  const double err = (R.transpose() * R - Mat3::Identity()).cwiseAbs().maxCoeff();
  if (!(err <= tol)) {
    std::ostringstream os;
    os << "pose matrix: rotation block is not orthonormal (max|RᵀR − I| = " << err << " > " << tol
       << "): " << format_values(m);
    throw InvalidValueError(os.str());
  }
  const double det = R.determinant();
  if (!(det > 0.0)) {
    std::ostringstream os;
    os << "pose matrix: rotation block has det = " << det
       << " (a reflection, not a rotation): " << format_values(m);
    throw InvalidValueError(os.str());
  }
  return m;
}

}  // namespace se3ba
