// Shared by the fuzz targets that build problems (bal_solve, bal_covariance, colmap_scene): the
// build options the BAL targets pick from the input's size, and the short solve.
#pragma once

#include <ceres/solver.h>

#include <cstddef>

#include "se3ba/problems/builder.h"

namespace se3ba {
namespace fuzz {

// Bits 0–4 of `size`: one of the eight parameterizations, the convention and the update side.
inline BuildOptions bal_build_options(std::size_t size) {
  const Parameterization parameterizations[] = {
      Parameterization::kSE3,          Parameterization::kSE3Quat,
      Parameterization::kSE3Decoupled, Parameterization::kSE3Chart,
      Parameterization::kQuat,         Parameterization::kQuatManifold,
      Parameterization::kYPR,          Parameterization::kAngleAxisAutodiff};
  BuildOptions options;
  options.parameterization = parameterizations[size % 8];
  options.convention = (size / 8) % 2 == 0 ? Convention::kWorldToCamera : Convention::kCameraPose;
  options.update = (size / 16) % 2 == 0 ? UpdateSide::kLeft : UpdateSide::kRight;
  return options;
}

// Two LM iterations with dense_schur and the problem's elimination order, silent.
inline ceres::Solver::Summary short_solve(BaProblem* problem) {
  ceres::Solver::Options solver;
  solver.linear_solver_type = ceres::DENSE_SCHUR;
  solver.max_num_iterations = 2;
  solver.logging_type = ceres::SILENT;
  problem->set_ordering(&solver);
  ceres::Solver::Summary summary;
  ceres::Solve(solver, &problem->problem(), &summary);
  return summary;
}

}  // namespace fuzz
}  // namespace se3ba
