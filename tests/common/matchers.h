// gtest assertion helpers shared by the tests: relative-error matchers that print both
// matrices on failure, an analytic Jacobian against both oracles (central differences and Jet
// autodiff), and a full-precision one-line form of a vector or matrix.
#pragma once

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <sstream>
#include <string>

#include "common/numeric_diff.h"

namespace se3ba::testing {

// relative_error(actual, expected) <= tol; on failure names `what` and prints both.
template <typename A, typename B>
::testing::AssertionResult close(const Eigen::MatrixBase<A>& actual,
                                 const Eigen::MatrixBase<B>& expected, double tol,
                                 const std::string& what) {
  const double err = relative_error(actual, expected);
  if (err <= tol) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure()
         << what << ": relative error " << err << " > " << tol << "\nactual:\n"
         << actual << "\nexpected:\n"
         << expected;
}

// relative_error(a, b) <= tol; on failure prints both.
inline ::testing::AssertionResult near(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b,
                                       double tol) {
  const double err = relative_error(a, b);
  if (err <= tol) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "relative error " << err << " > " << tol << "\nA =\n"
                                       << a << "\nB =\n"
                                       << b;
}

// mᵀ at full precision (a column vector prints on one line).
inline std::string str(const Eigen::Ref<const Eigen::MatrixXd>& m) {
  std::ostringstream os;
  os.precision(17);
  os << m.transpose();
  return os.str();
}

// m (row by row) at full precision.
template <typename Derived>
std::string matrix_str(const Eigen::MatrixBase<Derived>& m) {
  std::ostringstream os;
  os.precision(17);
  os << m;
  return os.str();
}

// The analytic Jacobian J (M×N) of f: R^N → R^M at x against both oracles: central differences
// of f_central (relative_error(J, ·) <= central_tol) and Jet autodiff of f_jet (<= jet_tol). On
// failure prints x, J, both oracles' Jacobians and both errors.
template <typename D, typename FCentral, typename FJet, int N>
::testing::AssertionResult matches_both_oracles(const Eigen::MatrixBase<D>& J, FCentral&& f_central,
                                                FJet&& f_jet, const Eigen::Matrix<double, N, 1>& x,
                                                double central_tol, double jet_tol) {
  constexpr int M = D::RowsAtCompileTime;
  static_assert(D::ColsAtCompileTime == N, "J must have one column per input");
  const Eigen::Matrix<double, M, N> J_central = central_diff<M, N>(f_central, x);
  const Eigen::Matrix<double, M, N> J_jet = jet_jacobian<M, N>(f_jet, x);
  const double err_central = relative_error(J, J_central);
  const double err_jet = relative_error(J, J_jet);
  if (err_central <= central_tol && err_jet <= jet_tol) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure()
         << "relative error vs central differences " << err_central << " (tolerance " << central_tol
         << "), vs Jet " << err_jet << " (tolerance " << jet_tol << ")\nx = " << str(x)
         << "\nanalytic:\n"
         << matrix_str(J) << "\ncentral differences:\n"
         << matrix_str(J_central) << "\nJet:\n"
         << matrix_str(J_jet);
}

// The same with one function, generic in the scalar, for both oracles.
template <typename D, typename F, int N>
::testing::AssertionResult matches_both_oracles(const Eigen::MatrixBase<D>& J, F&& f,
                                                const Eigen::Matrix<double, N, 1>& x,
                                                double central_tol, double jet_tol) {
  return matches_both_oracles(J, f, f, x, central_tol, jet_tol);
}

// m finite, symmetric and positive semi-definite, each to tol·(1 + |m|) (a covariance).
inline ::testing::AssertionResult is_symmetric_psd(const Eigen::MatrixXd& m, double tol) {
  if (!m.allFinite()) return ::testing::AssertionFailure() << "not finite:\n" << m;
  if ((m - m.transpose()).norm() > tol * (1 + m.norm())) {
    return ::testing::AssertionFailure() << "not symmetric:\n" << m;
  }
  const double min_eig = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(m).eigenvalues().minCoeff();
  if (min_eig < -tol * (1 + m.norm())) {
    return ::testing::AssertionFailure() << "eigenvalue " << min_eig << " < 0:\n" << m;
  }
  return ::testing::AssertionSuccess();
}

}  // namespace se3ba::testing
