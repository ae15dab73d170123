// Test oracles shared by every test: central differences, Jet autodiff, random poses.
#pragma once

#include <ceres/jet.h>
#include <ceres/rotation.h>

#include <Eigen/Core>
#include <random>
#include <type_traits>

#include "se3ba/core/types.h"

namespace se3ba::testing {

constexpr unsigned kSeed = 20101209;  // fixed: tests are deterministic

// The scalar type of an Eigen argument (double or a Jet), for generic lambdas given to the
// oracles below: using T = ScalarOf<decltype(x)>.
template <typename V>
using ScalarOf = typename std::decay_t<V>::Scalar;

// Central differences of f: R^N -> R^M at x, step h (relative to max(1,|x_i|)).
template <int M, int N, typename F>
Eigen::Matrix<double, M, N> central_diff(F&& f, const Eigen::Matrix<double, N, 1>& x,
                                         double h = 1e-6) {
  Eigen::Matrix<double, M, N> J;
  for (int i = 0; i < N; ++i) {
    const double step = h * std::max(1.0, std::abs(x[i]));
    Eigen::Matrix<double, N, 1> xp = x, xm = x;
    xp[i] += step;
    xm[i] -= step;
    const Eigen::Matrix<double, M, 1> fp = f(xp);
    const Eigen::Matrix<double, M, 1> fm = f(xm);
    J.col(i) = (fp - fm) / (2.0 * step);
  }
  return J;
}

// Forward-mode autodiff of a templated f: R^N -> R^M (f takes/returns Eigen vectors of T).
template <int M, int N, typename F>
Eigen::Matrix<double, M, N> jet_jacobian(F&& f, const Eigen::Matrix<double, N, 1>& x) {
  using JetT = ceres::Jet<double, N>;
  Eigen::Matrix<JetT, N, 1> xj;
  for (int i = 0; i < N; ++i) xj[i] = JetT(x[i], i);
  const Eigen::Matrix<JetT, M, 1> y = f(xj);
  Eigen::Matrix<double, M, N> J;
  for (int r = 0; r < M; ++r) J.row(r) = y[r].v.transpose();
  return J;
}

// Max |A − B| / max(1, max|B|): the relative error used by Jacobian tests.
template <typename A, typename B>
double relative_error(const Eigen::MatrixBase<A>& a, const Eigen::MatrixBase<B>& b) {
  return (a - b).cwiseAbs().maxCoeff() / std::max(1.0, b.cwiseAbs().maxCoeff());
}

// Exp(ω) for doubles and Jets, by Ceres' angle-axis → quaternion → matrix route (independent of
// lie.h). Not ceres::AngleAxisToRotationMatrix: its (1 − cos θ)·w·wᵀ term loses the derivative for
// θ ≈ 1e-8 (Jet errors ~1e-9 seen).
template <typename T>
Eigen::Matrix<T, 3, 3> exp_by_quaternion(const T* angle_axis) {
  T q[4];
  ceres::AngleAxisToQuaternion(angle_axis, q);
  Eigen::Matrix<T, 3, 3, Eigen::RowMajor> R;
  ceres::QuaternionToRotation(q, R.data());  // row-major output
  return R;
}

// Uniformly random unit quaternion [qr qx qy qz] with qr >= 0.
inline Quat random_quat(std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  Quat q(n(rng), n(rng), n(rng), n(rng));
  q.normalize();
  if (q[0] < 0) q = -q;
  return q;
}

inline Vec3 random_vec3(std::mt19937& rng, double scale = 1.0) {
  std::uniform_real_distribution<double> u(-scale, scale);
  return Vec3(u(rng), u(rng), u(rng));
}

}  // namespace se3ba::testing
