// gtest assertion helpers shared by the tests: relative-error matchers that print both
// matrices on failure, and a full-precision one-line form of a vector or matrix.
#pragma once

#include <gtest/gtest.h>

#include <Eigen/Core>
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

}  // namespace se3ba::testing
