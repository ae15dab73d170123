// ba_compare's analysis of several solves of one scene from one start: when each run gets
// within a relative tolerance of the best final cost, the summary table (Markdown), and the
// gnuplot SVG plots of cost against iteration and against time.
#pragma once

#include <string>
#include <vector>

#include "apps/solve_run.h"

namespace se3ba {

struct CompareRun {
  std::string name;  // the parameterization's name
  SolveResult result;
};

// The first trace row whose current-iterate cost (iterate_costs) is within rel_tol of `target`:
// cost <= target·(1 + rel_tol).
struct Reach {
  bool reached = false;
  int iteration = 0;
  double time_s = 0;
};
Reach first_reach(const std::vector<TraceRow>& trace, double target, double rel_tol);

// The lowest final cost among the runs with a usable solution; NaN if there is none.
double best_final_cost(const std::vector<CompareRun>& runs);

// The summary table: final cost, RMS px, iterations, iterations and time to reach within 1e-4
// and 1e-6 relative of the best final cost, total time, termination; `heading` (Markdown) above.
std::string summary_markdown(const std::vector<CompareRun>& runs, const std::string& heading);

// The gnuplot script drawing one curve per run against iteration (x = "iteration") or wall time
// (x = "time"), as SVG into `svg_path`: above the current-iterate cost (log scale), below its
// relative excess over the best final cost (log scale), where small differences between runs show.
std::string gnuplot_script(const std::vector<CompareRun>& runs, const std::string& x,
                           const std::string& title, const std::string& svg_path);

// Renders `svg_path` with `gnuplot` (path or name in PATH) atomically (a temporary SVG renamed
// when gnuplot succeeds). Throws FileIoError when gnuplot fails.
void render_plot(const std::string& gnuplot, const std::vector<CompareRun>& runs,
                 const std::string& x, const std::string& title, const std::string& svg_path);

}  // namespace se3ba
