// GradientChecker with an absolute floor for the test suite's cost oracles.
#pragma once

#include <ceres/gradient_checker.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <sstream>

namespace se3ba::testing {

// Central differences of a residual of size |r| resolve a derivative only to about ε·|r|/h (here
// ~1e-11 px per unit): entries nearer zero than that (a high-order distortion term near the optical
// axis, ∂uv/∂k4 = f·u·θ⁹/r) are the Jet twin's to check. GradientChecker::Probe at `relative`
// precision, where an entry also passes when its error is at most `absolute`.
inline ::testing::AssertionResult probe_jacobians(const ceres::GradientChecker& checker,
                                                  double const* const* parameters, double relative,
                                                  double absolute = 1e-9) {
  ceres::GradientChecker::ProbeResults results;
  if (checker.Probe(parameters, relative, &results)) return ::testing::AssertionSuccess();
  if (results.return_value == false || results.local_jacobians.empty()) {
    return ::testing::AssertionFailure() << results.error_log;
  }
  std::ostringstream bad;
  for (std::size_t b = 0; b < results.local_jacobians.size(); ++b) {
    const auto& analytic = results.local_jacobians[b];
    const auto& numeric = results.local_numeric_jacobians[b];
    for (int i = 0; i < analytic.rows(); ++i) {
      for (int j = 0; j < analytic.cols(); ++j) {
        const double a = analytic(i, j), n = numeric(i, j);
        const double error = std::abs(a - n);
        if (!std::isfinite(a) || !std::isfinite(n) ||
            (error > absolute && error > relative * std::max(std::abs(a), std::abs(n)))) {
          bad << "block " << b << " (" << i << ", " << j << "): analytic " << a << ", numeric " << n
              << "\n";
        }
      }
    }
  }
  if (bad.str().empty()) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << bad.str() << results.error_log;
}

}  // namespace se3ba::testing
