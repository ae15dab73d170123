// Ceres options of the tests' solves run to convergence.
#pragma once

#include <ceres/solver.h>

namespace se3ba::testing {

// `linear_solver`, at most `max_iterations`, and these function, gradient and parameter
// tolerances; every other option at Ceres' default.
inline ceres::Solver::Options tight_solver_options(ceres::LinearSolverType linear_solver,
                                                   int max_iterations, double function_tolerance,
                                                   double gradient_tolerance,
                                                   double parameter_tolerance) {
  ceres::Solver::Options options;
  options.linear_solver_type = linear_solver;
  options.max_num_iterations = max_iterations;
  options.function_tolerance = function_tolerance;
  options.gradient_tolerance = gradient_tolerance;
  options.parameter_tolerance = parameter_tolerance;
  return options;
}

}  // namespace se3ba::testing
