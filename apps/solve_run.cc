#include "apps/solve_run.h"

#include <algorithm>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <limits>
#include <new>
#include <sstream>

#include "apps/app_common.h"
#include "se3ba/io/atomic_file.h"

namespace se3ba {

ceres::CallbackReturnType TraceCallback::operator()(const ceres::IterationSummary& summary) {
  TraceRow row;
  row.iteration = summary.iteration;
  row.cost = summary.cost;
  row.cost_change = summary.cost_change;
  row.gradient_max_norm = summary.gradient_max_norm;
  row.step_norm = summary.step_norm;
  row.trust_region_radius = summary.trust_region_radius;
  row.linear_solver_iterations = summary.linear_solver_iterations;
  row.cumulative_time_s = summary.cumulative_time_in_seconds;
  row.step_is_successful = summary.step_is_successful;
  rows_.push_back(row);
  if (raise_sigint_at_ >= 0 && summary.iteration == raise_sigint_at_)
    raise_stop_signal_for_testing(SIGINT);
  if (allocation_failed()) return ceres::SOLVER_ABORT;  // the memory reserve is spent
  if (stop_signal_received()) {
    interrupted_ = true;
    return ceres::SOLVER_TERMINATE_SUCCESSFULLY;
  }
  return ceres::SOLVER_CONTINUE;
}

SolveResult solve_problem(BaProblem* problem, ceres::Solver::Options options, int raise_sigint_at) {
  SolveResult result;
  result.initial_rms_px = problem->rms_reprojection_error_px();
  if (options.use_inner_iterations && problem->chart_cache() != nullptr) {
    // Ceres rejects inner iterations on a problem with an EvaluationCallback.
    throw UsageError(
        "--inner_iterations does not work with --parameterization=se3_chart (its chart cache is "
        "a Ceres EvaluationCallback); use --parameterization=se3");
  }
  TraceCallback trace(raise_sigint_at);
  problem->set_ordering(&options);
  options.callbacks.push_back(&trace);
  set_in_solver(true);
  ceres::Solve(options, &problem->problem(), &result.summary);
  set_in_solver(false);
  throw_if_allocation_failed();
  // SuiteSparse out of memory comes back as a linear-solver FAILURE that does not say why.
  if (result.summary.termination_type == ceres::FAILURE && memory_nearly_exhausted()) {
    throw std::bad_alloc();
  }
  result.trace = trace.rows();
  result.interrupted = trace.interrupted() || stop_signal_received();
  result.final_rms_px = problem->rms_reprojection_error_px();
  return result;
}

bool solution_usable(const SolveResult& result) {
  return result.summary.IsSolutionUsable() && std::isfinite(result.summary.final_cost) &&
         result.summary.termination_type != ceres::FAILURE && std::isfinite(result.final_rms_px);
}

int solve_exit_code(const SolveResult& result) {
  if (result.interrupted) return kExitInterrupted;
  if (!solution_usable(result)) return kExitSolverFailure;
  return kExitOk;
}

namespace {

std::string csv_number(double value) {
  if (!std::isfinite(value)) return "";
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%.10g", value);
  return buffer;
}

}  // namespace

void write_trace_csv(const std::string& path, const std::vector<LabelledTrace>& traces,
                     const std::string& label_column) {
  write_file_atomically(path, [&](std::ostream& out) {
    if (!label_column.empty()) out << label_column << ",";
    out << "iteration,cost,cost_change,gradient_max_norm,step_norm,trust_region_radius,"
           "linear_solver_iterations,cumulative_time_s,step_is_successful\n";
    for (const auto& trace : traces) {
      for (const TraceRow& row : *trace.rows) {
        if (!label_column.empty()) out << trace.label << ",";
        out << row.iteration << "," << csv_number(row.cost) << "," << csv_number(row.cost_change)
            << "," << csv_number(row.gradient_max_norm) << "," << csv_number(row.step_norm) << ","
            << csv_number(row.trust_region_radius) << "," << row.linear_solver_iterations << ","
            << csv_number(row.cumulative_time_s) << "," << (row.step_is_successful ? 1 : 0) << "\n";
      }
    }
  });
}

nlohmann::json finite_or_null(double value) {
  if (std::isfinite(value)) return value;
  return nullptr;
}

// A cost or time Ceres computed; its −1 "not computed" sentinel (and non-finite values) as null.
nlohmann::json nonnegative_or_null(double value) {
  return std::isfinite(value) && value >= 0 ? nlohmann::json(value) : nlohmann::json(nullptr);
}

nlohmann::json solve_result_json(const SolveResult& result) {
  const ceres::Solver::Summary& s = result.summary;
  return {
      {"problem",
       {{"num_parameter_blocks", s.num_parameter_blocks},
        {"num_parameters", s.num_parameters},
        {"num_effective_parameters", s.num_effective_parameters},
        {"num_residual_blocks", s.num_residual_blocks},
        {"num_residuals", s.num_residuals}}},
      {"initial_cost", nonnegative_or_null(s.initial_cost)},
      {"final_cost", nonnegative_or_null(s.final_cost)},
      {"initial_rms_px", finite_or_null(result.initial_rms_px)},
      {"final_rms_px", finite_or_null(result.final_rms_px)},
      {"iterations",
       {{"successful", std::max(0, s.num_successful_steps)},
        {"unsuccessful", std::max(0, s.num_unsuccessful_steps)},
        {"total", std::max(0, s.num_successful_steps) + std::max(0, s.num_unsuccessful_steps)}}},
      {"termination",
       {{"type", ceres::TerminationTypeToString(s.termination_type)},
        {"message", s.message},
        {"usable", solution_usable(result)},
        {"interrupted", result.interrupted},
        {"recent_relative_decrease", finite_or_null(recent_relative_decrease(result.trace))},
        {"stop_signal", result.interrupted && stop_signal_received()
                            ? nlohmann::json(stop_signal_name())
                            : nlohmann::json(nullptr)}}},
      {"linear_solver_used", ceres::LinearSolverTypeToString(s.linear_solver_type_used)},
      {"num_threads_used", s.num_threads_used},
      {"time_seconds",
       {{"preprocessor", nonnegative_or_null(s.preprocessor_time_in_seconds)},
        {"residual_evaluation", nonnegative_or_null(s.residual_evaluation_time_in_seconds)},
        {"jacobian_evaluation", nonnegative_or_null(s.jacobian_evaluation_time_in_seconds)},
        {"linear_solver", nonnegative_or_null(s.linear_solver_time_in_seconds)},
        {"minimizer", nonnegative_or_null(s.minimizer_time_in_seconds)},
        {"postprocessor", nonnegative_or_null(s.postprocessor_time_in_seconds)},
        {"total", nonnegative_or_null(s.total_time_in_seconds)}}}};
}

std::vector<double> iterate_costs(const std::vector<TraceRow>& trace) {
  std::vector<double> costs;
  double current = trace.empty() ? 0.0 : trace.front().cost;
  for (const TraceRow& row : trace) {
    if (row.iteration == 0 || row.step_is_successful) current = row.cost;
    costs.push_back(current);
  }
  return costs;
}

double recent_relative_decrease(const std::vector<TraceRow>& trace, int window) {
  const std::vector<double> current = iterate_costs(trace);
  const int n = static_cast<int>(current.size()) - 1;  // iterations after iteration 0
  const int w = std::min(window, n);
  if (w < 1) return std::numeric_limits<double>::quiet_NaN();
  const double last = current.back();
  const double before = current[static_cast<std::size_t>(n - w)];
  if (!(last > 0) || !std::isfinite(last) || !std::isfinite(before))
    return std::numeric_limits<double>::quiet_NaN();
  return (before - last) / (w * last);
}

std::string human_summary(const SolveResult& result) {
  const ceres::Solver::Summary& s = result.summary;
  // Ceres leaves −1 sentinels in costs, counts and times it never computed.
  const auto cost = [](double c) {
    char b[32];
    if (std::isfinite(c) && c >= 0) {
      std::snprintf(b, sizeof(b), "%.6e", c);
      return std::string(b);
    }
    return std::string("n/a");
  };
  const auto seconds = [](double t) { return std::isfinite(t) && t >= 0 ? t : 0.0; };
  const int successful = std::max(0, s.num_successful_steps);
  const int unsuccessful = std::max(0, s.num_unsuccessful_steps);
  char buffer[512];
  std::ostringstream out;
  const auto px = [](double e) {
    char b[32];
    if (!std::isfinite(e)) return std::string("n/a");
    std::snprintf(b, sizeof(b), "%.4g px", e);
    return std::string(b);
  };
  std::snprintf(buffer, sizeof(buffer), "  cost %s -> %s   RMS %s -> %s\n",
                cost(s.initial_cost).c_str(), cost(s.final_cost).c_str(),
                px(result.initial_rms_px).c_str(), px(result.final_rms_px).c_str());
  out << buffer;
  std::snprintf(buffer, sizeof(buffer),
                "  %d iterations (%d successful, %d unsuccessful) in %.3f s "
                "(residuals %.3f s, Jacobians %.3f s, linear solver %.3f s)\n",
                successful + unsuccessful, successful, unsuccessful,
                seconds(s.total_time_in_seconds), seconds(s.residual_evaluation_time_in_seconds),
                seconds(s.jacobian_evaluation_time_in_seconds),
                seconds(s.linear_solver_time_in_seconds));
  out << buffer;
  out << "  termination: " << ceres::TerminationTypeToString(s.termination_type)
      << (result.interrupted ? " (interrupted by " + stop_signal_name() + ")" : "") << ": "
      << s.message << "\n";
  if (s.termination_type == ceres::NO_CONVERGENCE && !result.interrupted) {
    const double rate = recent_relative_decrease(result.trace);
    if (std::isfinite(rate)) {
      const int window = std::min(kRecentDecreaseWindow, static_cast<int>(result.trace.size()) - 1);
      const std::string over =
          window == 1 ? "its last iteration" : "the last " + std::to_string(window) + " iterations";
      std::snprintf(buffer, sizeof(buffer),
                    "  not converged: over %s the cost fell by %.2g of itself per iteration "
                    "(--num_iterations raises the limit; docs/cli.md)\n",
                    over.c_str(), rate);
      out << buffer;
    }
  }
  return out.str();
}

}  // namespace se3ba
