#!/usr/bin/env bash
# ba_solve against `colmap bundle_adjuster` (bench/compare_colmap.py) on the COLMAP models of
# bench/RESULTS.md: statue40 (when ../shared has it) and generated models of every camera model,
# each as given and with its points moved by 1 % of their depth (--perturb_depth=0.01).
#   bench/colmap_suite.sh [OUT_DIR] [compare_colmap.py flags, e.g. --one_core --reps 3]
# Environment: BA_SOLVE, BAL_TOOL (default build/apps/...), LAYOUTS (default "ring trajectory
# nadir"), MODELS (default every camera model of COLMAP 3.8, the one compared against). Writes OUT_DIR/<layout>_<start>.md and .json (the tables and every run's figures).
#   ring        40 images around an object, one camera shared by all (as statue40)
#   trajectory  50 images moving forward, one camera per image
#   nadir       64 images straight down on a flat ground, one shared camera: focal length and
#               flying height are one direction there (u = f·X/h), so it is nearly degenerate
set -euo pipefail
ROOT="$(cd "$(dirname "$0")/.." && pwd)"
OUT="${1:-$ROOT/build/colmap_suite}"
shift || true
BA_SOLVE="${BA_SOLVE:-$ROOT/build/apps/ba_solve}"
BAL_TOOL="${BAL_TOOL:-$ROOT/build/apps/bal_tool}"
LAYOUTS="${LAYOUTS:-ring trajectory nadir}"
MODELS="${MODELS:-simple_pinhole pinhole simple_radial radial opencv opencv_fisheye full_opencv fov
  simple_radial_fisheye radial_fisheye thin_prism_fisheye}"
mkdir -p "$OUT/models"

generate() {  # layout camera_model -> path of the generated model
  local layout="$1" model="$2" dir="$OUT/models/$1_$2"
  if [ ! -f "$dir/points3D.bin" ]; then
    rm -rf "$dir"
    case "$layout" in
      ring) args=(--num_cameras=40 --num_points=2000 --seed=4) ;;
      trajectory) args=(--num_cameras=50 --num_points=8000 --image_half_size=120 --seed=6
                        --shared_camera=false) ;;
      nadir) args=(--num_cameras=64 --num_points=10000 --image_half_size=150 --seed=5) ;;
      *) echo "colmap_suite: unknown layout $layout" >&2; exit 2 ;;
    esac
    "$BAL_TOOL" generate --format=colmap --camera_model="$model" --layout="$layout" "${args[@]}" \
      --output="$dir" > /dev/null
  fi
  echo "$dir"
}

for layout in $LAYOUTS; do
  models=()
  for m in $MODELS; do models+=("$(generate "$layout" "$m")"); done
  if [ "$layout" = ring ] && [ -d "$ROOT/../shared/data/colmap/statue40" ]; then
    models=("$ROOT/../shared/data/colmap/statue40" "${models[@]}")
  fi
  for perturb in 0 0.01; do
    name="$layout"_$([ "$perturb" = 0 ] && echo as_given || echo perturbed)
    echo "colmap_suite: $name" >&2
    python3 "$ROOT/bench/compare_colmap.py" --ba_solve "$BA_SOLVE" --perturb_depth="$perturb" \
      --json "$OUT/$name.json" "$@" "${models[@]}" | tee "$OUT/$name.md"
  done
done
