#include "apps/compare.h"

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <sstream>

#include "apps/process.h"
#include "se3ba/io/atomic_file.h"
#include "se3ba/io/scene.h"

namespace se3ba {
namespace {

std::string fmt(const char* format, double value) {
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), format, value);
  return buffer;
}

std::string gnuplot_quote(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("''") : std::string(1, c);
  return out + "'";
}

}  // namespace

Reach first_reach(const std::vector<TraceRow>& trace, double target, double rel_tol) {
  Reach reach;
  if (!std::isfinite(target)) return reach;
  const std::vector<double> costs = iterate_costs(trace);
  for (std::size_t i = 0; i < trace.size(); ++i) {
    if (std::isfinite(costs[i]) && costs[i] <= target * (1 + rel_tol)) {
      reach.reached = true;
      reach.iteration = trace[i].iteration;
      reach.time_s = trace[i].cumulative_time_s;
      return reach;
    }
  }
  return reach;
}

double best_final_cost(const std::vector<CompareRun>& runs) {
  double best = std::numeric_limits<double>::quiet_NaN();
  for (const CompareRun& run : runs) {
    if (!solution_usable(run.result)) continue;
    const double cost = run.result.summary.final_cost;
    if (std::isnan(best) || cost < best) best = cost;
  }
  return best;
}

std::string summary_markdown(const std::vector<CompareRun>& runs, const std::string& heading) {
  const double best = best_final_cost(runs);
  std::ostringstream out;
  out << heading << "\n\n";
  out << "Best final cost among the runs: " << (std::isfinite(best) ? fmt("%.9e", best) : "none")
      << ". \"to 1e-4\" / \"to 1e-6\": the first iteration (and the wall time) at which a run's "
         "cost is within that relative distance of the best final cost; \"—\" if never. "
         "\"iterations\": as Ceres counts them (iteration 0 included).\n\n";
  out << "| parameterization | final cost | RMS px | iterations | iters to 1e-4 | time to 1e-4 "
         "(s) | iters to 1e-6 | time to 1e-6 (s) | total time (s) | termination |\n";
  out << "| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | --- |\n";
  for (const CompareRun& run : runs) {
    const ceres::Solver::Summary& s = run.result.summary;
    const bool usable = solution_usable(run.result);
    const Reach r4 = first_reach(run.result.trace, best, 1e-4);
    const Reach r6 = first_reach(run.result.trace, best, 1e-6);
    const auto cell_iter = [](const Reach& r) {
      return r.reached ? std::to_string(r.iteration) : std::string("—");
    };
    const auto cell_time = [](const Reach& r) {
      return r.reached ? fmt("%.3f", r.time_s) : std::string("—");
    };
    out << "| " << run.name << " | " << (usable ? fmt("%.9e", s.final_cost) : std::string("failed"))
        << " | "
        << (std::isfinite(run.result.final_rms_px) ? fmt("%.4f", run.result.final_rms_px) : "—")
        << " | " << s.num_successful_steps + s.num_unsuccessful_steps << " | " << cell_iter(r4)
        << " | " << cell_time(r4) << " | " << cell_iter(r6) << " | " << cell_time(r6) << " | "
        << fmt("%.3f", s.total_time_in_seconds) << " | "
        << ceres::TerminationTypeToString(s.termination_type) << " |\n";
  }
  return out.str();
}

std::string gnuplot_script(const std::vector<CompareRun>& runs, const std::string& x,
                           const std::string& title, const std::string& svg_path) {
  const bool by_time = x == "time";
  const double best = best_final_cost(runs);
  std::ostringstream out;
  out.precision(12);
  // Per run: x, cost, (cost − best)/best (the excess; rows where it is not positive are dropped
  // from the lower panel by gnuplot's log scale).
  for (std::size_t i = 0; i < runs.size(); ++i) {
    out << "$run" << i << " << EOD\n";
    const std::vector<TraceRow>& trace = runs[i].result.trace;
    const std::vector<double> costs = iterate_costs(trace);
    for (std::size_t k = 0; k < trace.size(); ++k) {
      const double cost = costs[k];
      if (!(cost > 0) || !std::isfinite(cost) || !std::isfinite(trace[k].cumulative_time_s)) {
        continue;  // log scale: only positive, finite costs
      }
      const double excess = std::isfinite(best) ? (cost - best) / best : 0.0;
      out << (by_time ? trace[k].cumulative_time_s : static_cast<double>(trace[k].iteration)) << " "
          << cost << " " << (excess > 0 ? excess : 0.0) << "\n";
    }
    out << "EOD\n";
  }
  const auto plot_all = [&](int column) {
    std::ostringstream plot;
    plot << "plot ";
    for (std::size_t i = 0; i < runs.size(); ++i) {
      if (i > 0) plot << ", \\\n     ";
      plot << "$run" << i << " using 1:($" << column << " > 0 ? $" << column
           << " : NaN) with linespoints pointsize 0.5 linewidth 1.5 title "
           << gnuplot_quote(runs[i].name);
    }
    if (runs.empty()) plot << "NaN notitle";
    plot << "\n";
    return plot.str();
  };
  out << "set terminal svg size 900,760 dynamic enhanced font 'Helvetica,13' background rgb "
         "'white'\n";
  out << "set output " << gnuplot_quote(svg_path) << "\n";
  out << "set multiplot layout 2,1 title " << gnuplot_quote(title) << " noenhanced\n";
  out << "set logscale y\nset format y '10^{%L}'\nset grid\nset key outside right top noenhanced\n";
  out << "set xlabel " << (by_time ? "'wall time (s)'" : "'iteration'") << "\n";
  out << "set ylabel 'cost  (1/2 sum |r|^2, px^2)'\n";
  out << plot_all(2);
  out << "set ylabel '(cost - best final) / best final'\n";
  out << plot_all(3);
  out << "unset multiplot\nunset output\n";
  return out.str();
}

void render_plot(const std::string& gnuplot, const std::vector<CompareRun>& runs,
                 const std::string& x, const std::string& title, const std::string& svg_path) {
  namespace fs = std::filesystem;
  const fs::path target(svg_path);
  const fs::path dir = target.has_parent_path() ? target.parent_path() : fs::path(".");
  const std::string stem = "." + target.filename().string() + ".tmp-" + std::to_string(getpid());
  const fs::path tmp_svg = dir / (stem + ".svg");
  const fs::path script = dir / (stem + ".gp");
  write_file_atomically(script.string(), [&](std::ostream& out) {
    out << gnuplot_script(runs, x, title, tmp_svg.string());
  });
  const ProcessResult run = run_process({gnuplot, script.string()});
  std::error_code ec;
  fs::remove(script, ec);
  if (run.exit_code != 0 || !fs::exists(tmp_svg) || fs::file_size(tmp_svg, ec) == 0) {
    fs::remove(tmp_svg, ec);
    throw FileIoError("gnuplot (" + gnuplot + ") failed to render " + svg_path + ": " + run.output);
  }
  // Through write_file_atomically, so a symlinked, device or FIFO path is treated as every other
  // output (the plot is small: a copy costs nothing).
  std::ifstream rendered(tmp_svg, std::ios::binary);
  const std::string svg((std::istreambuf_iterator<char>(rendered)),
                        std::istreambuf_iterator<char>());
  rendered.close();
  fs::remove(tmp_svg, ec);
  write_file_atomically(svg_path, [&svg](std::ostream& out) { out << svg; });
}

}  // namespace se3ba
