#!/usr/bin/env bash
# Installs the dependencies, builds se3ba and runs the main job: ba_solve on a scene shipped in data/.
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD_DIR="${BUILD_DIR:-build}"
bash scripts/install_deps.sh
cmake -S . -B "$BUILD_DIR" -DCMAKE_BUILD_TYPE=Release
cmake --build "$BUILD_DIR" -j"$(nproc)" --target ba_solve
mkdir -p out
"$BUILD_DIR"/apps/ba_solve --input=data/ring-10-500.txt --output=out/solved.txt \
  --report=out/report.json --trace=out/trace.csv "$@"
