// The tangent → ε oracle of the covariance tests: central differences of the left perturbation
// ε of an image's T_world_cam through the update (manifold Plus, or x + δ) of its pose blocks.
#pragma once

#include <ceres/manifold.h>
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <algorithm>
#include <vector>

#include "se3ba/core/lie.h"
#include "se3ba/core/matrix_ops.h"
#include "se3ba/problems/builder.h"

namespace se3ba::testing {

// Central differences of ε (T_world_cam(x ⊞ δ) = e^ε·T_world_cam(x)) over the tangent of each
// block `blocks` names, side by side.
inline Eigen::MatrixXd central_difference_eps(BaProblem* problem, int camera,
                                              const std::vector<double*>& blocks) {
  constexpr double kStep = 1e-6;
  ceres::Problem& p = problem->problem();
  const PoseMat T0_inv = inverse(problem->T_world_cam(camera));
  std::vector<Eigen::MatrixXd> parts;
  for (double* block : blocks) {
    const int ambient = p.ParameterBlockSize(block);
    const int tangent = p.ParameterBlockTangentSize(block);
    const ceres::Manifold* manifold = p.GetManifold(block);
    const std::vector<double> x0(block, block + ambient);
    const auto eps_at = [&](int k, double step) {
      std::vector<double> delta(tangent, 0.0);
      delta[k] = step;
      if (manifold != nullptr) {
        EXPECT_TRUE(manifold->Plus(x0.data(), delta.data(), block));
      } else {
        for (int i = 0; i < ambient; ++i) block[i] = x0[i] + delta[i];
      }
      const Vec6 eps = se3_log(compose(problem->T_world_cam(camera), T0_inv));
      std::copy(x0.begin(), x0.end(), block);
      return eps;
    };
    Eigen::MatrixXd J(6, tangent);
    for (int k = 0; k < tangent; ++k)
      J.col(k) = (eps_at(k, kStep) - eps_at(k, -kStep)) / (2 * kStep);
    parts.push_back(J);
  }
  Eigen::MatrixXd J(6, 0);
  for (const Eigen::MatrixXd& part : parts) {
    Eigen::MatrixXd joined(6, J.cols() + part.cols());
    joined << J, part;
    J = joined;
  }
  return J;
}

}  // namespace se3ba::testing
