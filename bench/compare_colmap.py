#!/usr/bin/env python3
"""se3ba's ba_solve against `colmap bundle_adjuster` on COLMAP sparse models.

For every model and repetition, the two commands run back to back (interleaved, the order
alternating), each on the same input, and the script reports per model (medians over the
repetitions):
  - whole-command wall time (read, solve, write) of each and the ratio se3ba / COLMAP;
  - time to reach within --rel_tol (1e-6) of the best final cost of the two, from each solver's
    per-iteration log (Ceres' cumulative time since Solve(): COLMAP's `total_time` column,
    ba_solve's trace `cumulative_time_s`), and the ratio;
  - initial and final costs, iterations.
COLMAP runs with its defaults (all tolerances zero, refine focal length and extra parameters, not
the principal point; trivial loss; first image fixed and the second's tx) and with all cores
(COLMAP has no thread option): ba_solve gets --num_threads equal to the core count unless
--se3ba_threads says otherwise. Perturbed starts: --perturb_depth=0.01 moves every 3D point by
Gaussian noise of 1 % of its depth in the first image that sees it (as a fresh triangulation
would leave it), seeded, in a copy of the model. Unless --one_core, the core-to-core round trip
of a cache line and the two CPUs' parallel compute fraction (bench/core_latency, --core_latency)
are measured before and after every repetition and their ranges printed per model: on a shared
VM they decide what two threads are worth (RESULTS.md). --state=fast|slow runs every repetition
in one state of the machine: it waits for it, and repeats a repetition the machine left it during.

  python3 bench/compare_colmap.py --ba_solve build/apps/ba_solve --reps 3 MODEL_DIR [...]
"""
import argparse
import csv
import json
import math
import os
import random
import re
import shutil
import statistics
import subprocess
import sys
import tempfile
import time

# Ceres' iteration line: iter cost cost_change |gradient| |step| tr_ratio tr_radius ls_iter
# iter_time total_time.
ITER = re.compile(r"^\s*(\d+)\s+([-+0-9.eE]+)\s+([-+0-9.eE]+)\s+\S+\s+\S+\s+([-+0-9.eE]+)\s+\S+\s+\d+\s+\S+\s+([-+0-9.eE]+)\s*$")
# Ceres' Solver::Options::min_relative_decrease, which COLMAP keeps: a step is accepted when its
# tr_ratio exceeds it.
MIN_RELATIVE_DECREASE = 1e-3


def run(cmd):
    start = time.perf_counter()
    proc = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    wall = time.perf_counter() - start
    if proc.returncode != 0:
        sys.exit(f"compare_colmap: {' '.join(cmd)} failed ({proc.returncode}):\n{proc.stdout}")
    return wall, proc.stdout


def probe_machine(probe):
    """(core-to-core round trip in ns, parallel compute fraction) from bench/core_latency, or
    (None, None)."""
    if not probe or not os.path.exists(probe):
        return None, None
    out = subprocess.run([probe], stdout=subprocess.PIPE, text=True).stdout
    m = re.search(r": ([0-9.]+) ns; parallel compute ([0-9.]+)", out)
    return (float(m.group(1)), float(m.group(2))) if m else (None, None)


def colmap_iterations(log):
    """(iteration, current iterate's cost, total_time) per iteration line. A rejected step's line
    holds the cost of the candidate it rejected, so the current cost moves only on iteration 0
    and on accepted steps (tr_ratio > MIN_RELATIVE_DECREASE)."""
    rows = []
    for line in log.splitlines():
        m = ITER.match(line)
        if m:
            it, cost, ratio = int(m.group(1)), float(m.group(2)), float(m.group(4))
            if it == 0 or not rows or (ratio > MIN_RELATIVE_DECREASE and math.isfinite(cost)):
                current = cost
            rows.append((it, current, float(m.group(5))))
    return rows  # (iteration, cost, total_time)


def check_colmap_final_cost(rows, log):
    """The final cost read from the iteration lines must be the one COLMAP's report prints,
    "Final cost : X [px]" with X = √(cost / residuals) to 6 digits (or 6 decimals)."""
    px = re.search(r"Final cost\s*:\s*([0-9.eE+-]+)\s*\[px\]", log)
    residuals = re.search(r"Residuals\s*:\s*(\d+)", log)
    if not (px and residuals and rows):
        sys.exit("compare_colmap: COLMAP's log has no iteration lines or no final report")
    reported_px = float(px.group(1))
    read_px = math.sqrt(rows[-1][1] / int(residuals.group(1)))
    if abs(read_px - reported_px) > 5e-6 * reported_px + 5e-7:
        sys.exit(f"compare_colmap: the final cost read from COLMAP's iteration lines, "
                 f"{rows[-1][1]} ({read_px} px), is not its report's {reported_px} px")


def se3ba_iterations(trace_path):
    """(iteration, current iterate's cost, cumulative_time_s) per trace row: as for COLMAP, a
    rejected step's row (step_is_successful 0) holds its candidate's cost."""
    rows = []
    with open(trace_path) as f:
        for r in csv.DictReader(f):
            it = int(r["iteration"])
            if it == 0 or not rows or r["step_is_successful"] == "1":
                current = float(r["cost"])
            rows.append((it, current, float(r["cumulative_time_s"])))
    return rows


def time_to(rows, target):
    for it, cost, t in rows:
        if cost <= target:
            return t, it
    return math.nan, -1


def median_never_last(values):
    """Median of times (or iteration counts) where NaN means "never got there": such a run ranks
    after every run that did, so the median is NaN only when most runs never got there."""
    ranked = sorted((math.inf if math.isnan(v) or v < 0 else v) for v in values)
    m = statistics.median(ranked)
    return math.nan if math.isinf(m) else m


def time_ratio(se3ba_s, colmap_s):
    """se3ba / COLMAP time to the tolerance; +inf when only COLMAP got there, 0 when only se3ba
    did (one of them always does: the tolerance is relative to the better final cost)."""
    se3ba_s = math.inf if math.isnan(se3ba_s) else se3ba_s
    colmap_s = math.inf if math.isnan(colmap_s) else colmap_s
    return se3ba_s / colmap_s


def fmt_ratio(value):
    if math.isinf(value):
        return "se3ba never"
    return "COLMAP never" if value == 0 else f"{value:.2f}"


def quat_to_rotation(w, x, y, z):
    n = math.sqrt(w * w + x * x + y * y + z * z)
    w, x, y, z = w / n, x / n, y / n, z / n
    return [[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]]


def perturbed_copy(model, out_dir, depth_fraction, seed, work):
    """A copy of `model` with points moved by N(0, (depth_fraction·depth)²) per coordinate."""
    txt = os.path.join(work, "txt")
    os.makedirs(txt, exist_ok=True)
    run(["colmap", "model_converter", "--input_path", model, "--output_path", txt,
         "--output_type", "TXT"])
    poses = {}
    with open(os.path.join(txt, "images.txt")) as f:
        lines = [l for l in f if not l.startswith("#")]
    for i in range(0, len(lines), 2):
        v = lines[i].split()
        poses[int(v[0])] = (quat_to_rotation(*map(float, v[1:5])), list(map(float, v[5:8])))
    rng = random.Random(seed)
    out_lines = []
    with open(os.path.join(txt, "points3D.txt")) as f:
        for line in f:
            if line.startswith("#"):
                out_lines.append(line)
                continue
            v = line.split()
            X = list(map(float, v[1:4]))
            R, t = poses[int(v[8])]
            depth = abs(sum(R[2][k] * X[k] for k in range(3)) + t[2])
            X = [X[k] + rng.gauss(0.0, depth_fraction * depth) for k in range(3)]
            v[1:4] = [repr(c) for c in X]
            out_lines.append(" ".join(v) + "\n")
    with open(os.path.join(txt, "points3D.txt"), "w") as f:
        f.writelines(out_lines)
    os.makedirs(out_dir, exist_ok=True)
    run(["colmap", "model_converter", "--input_path", txt, "--output_path", out_dir,
         "--output_type", "BIN"])


def fmt_ns(value):
    return "no probe" if value is None else f"{value:.0f} ns"


def state_of(round_trip_ns, fast_below_ns):
    """'fast' or 'slow' for a probed round trip, None when there is none."""
    if round_trip_ns is None:
        return None
    return "fast" if round_trip_ns < fast_below_ns else "slow"


def wait_for_state(probe, state, fast_below_ns, wait_s):
    """Probes the machine until it is in `state` ('any' returns at once) and returns the probe's
    (round trip, compute fraction); exits when `wait_s` pass first or there is no probe."""
    deadline = time.monotonic() + wait_s
    while True:
        round_trip, compute = probe_machine(probe)
        if state == "any":
            return round_trip, compute
        if round_trip is None:
            sys.exit(f"compare_colmap: --state={state} needs the probe ({probe or 'not found'}): "
                     "build bench/core_latency")
        if state_of(round_trip, fast_below_ns) == state:
            return round_trip, compute
        if time.monotonic() > deadline:
            sys.exit(f"compare_colmap: the machine did not reach the {state} state within "
                     f"{wait_s:g} s (last round trip {round_trip:.0f} ns)")
        time.sleep(5)


def value_range(values, digits):
    if not values:
        return "—"
    lo, hi = f"{min(values):.{digits}f}", f"{max(values):.{digits}f}"
    return lo if lo == hi else f"{lo}–{hi}"


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("models", nargs="+")
    p.add_argument("--ba_solve", default="build/apps/ba_solve")
    p.add_argument("--reps", type=int, default=3)
    p.add_argument("--rel_tol", type=float, default=1e-6)
    p.add_argument("--se3ba_threads", type=int, default=os.cpu_count())
    p.add_argument("--perturb_depth", type=float, default=0.0)
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--json", default="", help="write every run's figures here")
    p.add_argument("--extra", default="", help="extra ba_solve flags, space-separated")
    p.add_argument("--state", choices=["any", "fast", "slow"], default="any",
                   help="run each repetition only in this state of the machine (round trip "
                        "below --fast_below_ns: fast), waiting for it and repeating a "
                        "repetition the machine left it during (RESULTS.md, two threads)")
    p.add_argument("--fast_below_ns", type=float, default=200.0)
    p.add_argument("--state_wait_s", type=float, default=900.0)
    p.add_argument("--core_latency", default="",
                   help="the core-to-core latency probe (default: bench/core_latency beside "
                        "ba_solve's build directory)")
    p.add_argument("--one_core", action="store_true",
                   help="pin both commands to one core (taskset -c 0) and run ba_solve with one "
                        "thread: the same compute for both (COLMAP has no thread option)")
    args = p.parse_args()

    if args.one_core and args.state != "any":
        p.error("--state needs two cores; --one_core runs on one")
    pin = ["taskset", "-c", "0"] if args.one_core else []
    if args.one_core:
        args.se3ba_threads = 1
    probe = args.core_latency or os.path.join(
        os.path.dirname(os.path.dirname(os.path.abspath(args.ba_solve))), "bench", "core_latency")
    results = []
    for model in args.models:
        work = tempfile.mkdtemp(prefix="se3ba_compare_colmap_")
        # COLMAP's glog files (several per run, /tmp by default) go with the scratch folder.
        os.environ["GLOG_log_dir"] = work
        try:
            source = model
            if args.perturb_depth > 0:
                source = os.path.join(work, "perturbed")
                perturbed_copy(model, source, args.perturb_depth, args.seed, work)
            def run_pair(rep):
                order = ["colmap", "se3ba"] if rep % 2 == 0 else ["se3ba", "colmap"]
                run_figures = {}
                for who in order:
                    out = os.path.join(work, f"out_{who}_{rep}")
                    shutil.rmtree(out, ignore_errors=True)
                    if who == "colmap":
                        os.makedirs(out)
                        wall, log = run(pin + ["colmap", "bundle_adjuster", "--input_path",
                                               source, "--output_path", out])
                        rows = colmap_iterations(log)
                        check_colmap_final_cost(rows, log)
                    else:
                        trace = os.path.join(work, "trace.csv")
                        report = os.path.join(work, "report.json")
                        cmd = pin + [args.ba_solve, f"--input={source}", f"--output={out}",
                               f"--trace={trace}", f"--report={report}", "--progress=false",
                               f"--num_threads={args.se3ba_threads}"] + args.extra.split()
                        wall, _ = run(cmd)
                        rows = se3ba_iterations(trace)
                    run_figures[who] = {"wall_s": wall, "rows": rows}
                best = min(min(c for _, c, _ in run_figures[w]["rows"]) for w in run_figures)
                for w in run_figures:
                    t, it = time_to(run_figures[w]["rows"], best * (1 + args.rel_tol))
                    rows = run_figures[w]["rows"]
                    run_figures[w].update({"time_to_tol_s": t, "iterations_to_tol": it,
                                           "initial_cost": rows[0][1], "final_cost": rows[-1][1],
                                           "iterations": rows[-1][0]})
                    del run_figures[w]["rows"]
                return run_figures

            runs = []
            for rep in range(args.reps):
                for attempt in range(1, 6):
                    round_trip, compute = ((None, None) if args.one_core else
                                           wait_for_state(probe, args.state, args.fast_below_ns,
                                                          args.state_wait_s))
                    run_figures = run_pair(rep)
                    after, _ = (None, None) if args.one_core else probe_machine(probe)
                    if args.state == "any" or state_of(after, args.fast_below_ns) == args.state:
                        break
                    if attempt < 5:
                        print(f"compare_colmap: {model} repetition {rep + 1}: the machine left the "
                              f"{args.state} state during the run ({fmt_ns(round_trip)} → "
                              f"{fmt_ns(after)}); again (attempt {attempt + 1})", file=sys.stderr)
                else:
                    sys.exit(f"compare_colmap: {model}: five attempts at repetition {rep + 1} "
                             f"left the {args.state} state")
                run_figures["core_round_trip_ns"] = round_trip
                run_figures["core_round_trip_after_ns"] = after
                run_figures["parallel_compute"] = compute
                runs.append(run_figures)
            med = lambda who, key: median_never_last(r[who][key] for r in runs)
            summary = {
                "model": model, "perturb_depth": args.perturb_depth, "reps": args.reps,
                "colmap_wall_s": med("colmap", "wall_s"), "se3ba_wall_s": med("se3ba", "wall_s"),
                "colmap_time_to_tol_s": med("colmap", "time_to_tol_s"),
                "se3ba_time_to_tol_s": med("se3ba", "time_to_tol_s"),
                "colmap_iterations_to_tol": med("colmap", "iterations_to_tol"),
                "se3ba_iterations_to_tol": med("se3ba", "iterations_to_tol"),
                "colmap_final_cost": med("colmap", "final_cost"),
                "se3ba_final_cost": med("se3ba", "final_cost"),
                "initial_cost": runs[0]["se3ba"]["initial_cost"],
                "colmap_initial_cost": runs[0]["colmap"]["initial_cost"],
                "wall_ratio": statistics.median(r["se3ba"]["wall_s"] / r["colmap"]["wall_s"] for r in runs),
                "time_to_tol_ratio": statistics.median(
                    time_ratio(r["se3ba"]["time_to_tol_s"], r["colmap"]["time_to_tol_s"])
                    for r in runs),
                "core_round_trip_ns": [r[k] for r in runs
                                       for k in ("core_round_trip_ns", "core_round_trip_after_ns")
                                       if r[k] is not None],
                "parallel_compute": [r["parallel_compute"] for r in runs
                                     if r["parallel_compute"] is not None],
                "runs": runs,
            }
            results.append(summary)
        finally:
            shutil.rmtree(work, ignore_errors=True)

    print(f"| model | start | whole command se3ba / COLMAP (s) | ratio | to {args.rel_tol:g} of best "
          "se3ba / COLMAP (s) | ratio | iterations to tol | final cost se3ba / COLMAP | "
          "core-to-core round trip (ns) | parallel compute |")
    print("|---|---|---:|---:|---:|---:|---:|---:|---:|---:|")
    for s in results:
        start = f"points ±{s['perturb_depth']:g}·depth" if s["perturb_depth"] else "as given"
        print(f"| {os.path.basename(os.path.normpath(s['model']))} | {start} | "
              f"{s['se3ba_wall_s']:.3f} / {s['colmap_wall_s']:.3f} | {s['wall_ratio']:.2f} | "
              f"{s['se3ba_time_to_tol_s']:.3f} / {s['colmap_time_to_tol_s']:.3f} | "
              f"{fmt_ratio(s['time_to_tol_ratio'])} | {s['se3ba_iterations_to_tol']:g} / "
              f"{s['colmap_iterations_to_tol']:g} | {s['se3ba_final_cost']:.7g} / "
              f"{s['colmap_final_cost']:.7g} | {value_range(s['core_round_trip_ns'], 0)} | "
              f"{value_range(s['parallel_compute'], 2)} |")
    if args.json:
        with open(args.json, "w") as f:
            json.dump(results, f, indent=2)


if __name__ == "__main__":
    main()
