// Shared by the fuzz targets that solve (bal_solve, colmap_scene): the short solve they run.
#pragma once

#include <ceres/solver.h>

#include "se3ba/problems/builder.h"

namespace se3ba {
namespace fuzz {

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
