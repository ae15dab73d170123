// One Ceres solve of a BaProblem as the tools run it: a per-iteration trace (an
// IterationCallback that also stops the solve on a stop signal), the exit-code decision, the trace
// CSV, and the report / human-summary forms of the result.
#pragma once

#include <ceres/iteration_callback.h>
#include <ceres/solver.h>

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "se3ba/problems/builder.h"

namespace se3ba {

// One row of --trace: the ceres::IterationSummary fields of one iteration. As Ceres reports it,
// `cost` of an unsuccessful (rejected) step is the rejected candidate's cost.
struct TraceRow {
  int iteration = 0;
  double cost = 0;
  double cost_change = 0;
  double gradient_max_norm = 0;
  double step_norm = 0;
  double trust_region_radius = 0;
  int linear_solver_iterations = 0;
  double cumulative_time_s = 0;  // wall time since Solve() was called
  bool step_is_successful = false;
};

// Records every iteration; returns SOLVER_TERMINATE_SUCCESSFULLY once a stop signal (SIGINT,
// SIGTERM, SIGHUP) was received (Ceres then keeps the last accepted iterate). raise_sigint_at >= 0
// raises SIGINT at that iteration (test hook for the Ctrl-C path).
class TraceCallback : public ceres::IterationCallback {
 public:
  explicit TraceCallback(int raise_sigint_at = -1) : raise_sigint_at_(raise_sigint_at) {}
  ceres::CallbackReturnType operator()(const ceres::IterationSummary& summary) override;
  const std::vector<TraceRow>& rows() const { return rows_; }
  bool interrupted() const { return interrupted_; }

 private:
  int raise_sigint_at_;
  bool interrupted_ = false;
  std::vector<TraceRow> rows_;
};

struct SolveResult {
  ceres::Solver::Summary summary;
  std::vector<TraceRow> trace;
  double initial_rms_px = 0;
  double final_rms_px = 0;
  bool interrupted = false;
};

// Solves `problem` in place with `options` (its ordering is set by BaProblem::set_ordering; a
// TraceCallback is added).
SolveResult solve_problem(BaProblem* problem, ceres::Solver::Options options,
                          int raise_sigint_at = -1);

// True when the solution can be used: Ceres says so, the final cost is finite and the solve did
// not end in FAILURE.
bool solution_usable(const SolveResult& result);

// kExitInterrupted if interrupted, kExitSolverFailure if !solution_usable, else kExitOk
// (CONVERGENCE, or NO_CONVERGENCE at an iteration/time limit with a usable solution).
int solve_exit_code(const SolveResult& result);

// Writes the trace CSV atomically. Columns: [label_column,] iteration, cost, cost_change,
// gradient_max_norm, step_norm, trust_region_radius, linear_solver_iterations,
// cumulative_time_s, step_is_successful. Non-finite values are written as empty fields.
struct LabelledTrace {
  std::string label;
  const std::vector<TraceRow>* rows;
};
void write_trace_csv(const std::string& path, const std::vector<LabelledTrace>& traces,
                     const std::string& label_column = "");

// The figures of a solve for --report: costs, RMS, iterations successful/unsuccessful,
// termination, time split (residual / Jacobian evaluation, linear solver, total), problem sizes.
nlohmann::json solve_result_json(const SolveResult& result);

// The cost of the current iterate after each trace row: Ceres reports a rejected step's
// candidate cost in its row, so such rows keep the previous accepted cost.
std::vector<double> iterate_costs(const std::vector<TraceRow>& trace);

// How fast the cost still fell where a solve stopped: over its last `window` iterations (fewer
// if it ran fewer), the decrease of the current iterate's cost (iterate_costs) per iteration,
// relative to the final cost. NaN when it ran no iteration or the final cost is not positive and
// finite.
constexpr int kRecentDecreaseWindow = 10;
double recent_relative_decrease(const std::vector<TraceRow>& trace,
                                int window = kRecentDecreaseWindow);

// A few lines for a human: costs, RMS px, iterations, time, termination; for a solve that
// stopped at an iteration or time limit, how fast its cost was still falling.
std::string human_summary(const SolveResult& result);

// A finite double as is; non-finite as JSON null (JSON has no NaN).
nlohmann::json finite_or_null(double value);

// A cost or time: non-negative finite as is; Ceres' −1 "not computed" sentinel or non-finite as
// null.
nlohmann::json nonnegative_or_null(double value);

}  // namespace se3ba
