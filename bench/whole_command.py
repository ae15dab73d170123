#!/usr/bin/env python3
"""Whole-command wall time of ba_solve on BAL scenes: read, build, solve, write.

For every scene and repetition the commands below run back to back (interleaved, the order
rotating), pinned to one core, each writing its solved scene, and the script reports per scene the
medians of
  - the wall time of the whole command, and its ratio to the baseline's;
  - the solve (Ceres' Solve(), from the report) and the rest (reading, building, writing);
  - iterations and final cost.
Commands:
  se3ba      ba_solve with its defaults (se3_chart about each camera's point centroid, dense
             Schur up to 100 cameras, huge pages for the heap where the kernel offers them);
  no_hp      the same with SE3BA_HUGE_PAGES=0 (what the huge pages are worth);
  baseline   ba_solve --parameterization=angle_axis_autodiff with the options of Ceres'
             bundle_adjuster example (sparse Schur, Jacobi, LM) and, as a plain program like the
             example, 4 KiB pages (SE3BA_HUGE_PAGES=0): Ceres autodiff of the same model, read
             and written by the same code.
All three stop on Ceres' default tolerances (function_tolerance 1e-6) or 50 iterations.

  python3 bench/whole_command.py --ba_solve build/apps/ba_solve --reps 5 SCENE.txt [...]
"""
import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time

COMMANDS = {
    "se3ba": ([], {}),
    "no_hp": ([], {"SE3BA_HUGE_PAGES": "0"}),
    "baseline": (["--parameterization=angle_axis_autodiff", "--linear_solver=sparse_schur",
                  "--preconditioner=jacobi"], {"SE3BA_HUGE_PAGES": "0"}),
}


def run(ba_solve, scene, flags, env_extra, out_dir, core):
    report = os.path.join(out_dir, "report.json")
    env = dict(os.environ)
    env.update(env_extra)
    argv = ["taskset", "-c", str(core), ba_solve, "--input=" + scene, "--progress=false",
            "--num_threads=1", "--output=" + os.path.join(out_dir, "solved.txt"),
            "--report=" + report] + flags
    start = time.perf_counter()
    subprocess.run(argv, env=env, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    wall = time.perf_counter() - start
    with open(report) as f:
        r = json.load(f)
    solve = r["time_seconds"]["total"]
    iterations = r["iterations"]["successful"] + r["iterations"]["unsuccessful"]
    return {"wall": wall, "solve": solve, "rest": wall - solve, "iterations": iterations,
            "final_cost": r["final_cost"], "huge_pages": r["machine"].get("malloc_huge_pages")}


def main():
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--ba_solve", default="build/apps/ba_solve")
    parser.add_argument("--reps", type=int, default=5)
    parser.add_argument("--core", type=int, default=0)
    parser.add_argument("--json", help="write every run's figures here")
    parser.add_argument("scenes", nargs="+")
    args = parser.parse_args()
    names = list(COMMANDS)
    everything = {}
    print("| scene | command | whole command (s) | ratio | solve (s) | read, build, write (s) | "
          "iterations | final cost | huge pages |")
    print("|---|---|---:|---:|---:|---:|---:|---:|---|")
    for scene in args.scenes:
        runs = {name: [] for name in names}
        with tempfile.TemporaryDirectory(prefix="se3ba_whole_") as out_dir:
            for rep in range(args.reps):
                order = names[rep % len(names):] + names[:rep % len(names)]
                for name in order:
                    flags, env = COMMANDS[name]
                    runs[name].append(run(args.ba_solve, scene, flags, env, out_dir, args.core))
        everything[scene] = runs
        med = {name: {k: statistics.median(r[k] for r in runs[name])
                      for k in ("wall", "solve", "rest", "iterations", "final_cost")}
               for name in names}
        for name in names:
            m = med[name]
            print(f"| {os.path.basename(scene)} | {name} | {m['wall']:.3f} | "
                  f"{m['wall'] / med['baseline']['wall']:.3f} | {m['solve']:.3f} | "
                  f"{m['rest']:.3f} | {m['iterations']:.0f} | {m['final_cost']:.7e} | "
                  f"{runs[name][0]['huge_pages']} |")
        sys.stdout.flush()
    if args.json:
        with open(args.json, "w") as f:
            json.dump(everything, f, indent=1)


if __name__ == "__main__":
    main()
