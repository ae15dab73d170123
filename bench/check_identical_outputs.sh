#!/usr/bin/env bash
# Behaviour check for refactorings: runs two ba_solve binaries (a reference build and the current
# one) on the same scenes with every parameterization, both conventions and both camera block
# layouts (and the pinhole model where supported), and requires the solved BAL files to be
# byte-identical and the reports' cost figures equal.
#   bash bench/check_identical_outputs.sh OLD_BA_SOLVE NEW_BA_SOLVE [SCENE ...]
# Default scenes: data/*.txt, and the Ladybug problem of ../shared/data/bal when present.
set -euo pipefail
cd "$(dirname "$0")/.."
old="$1"
new="$2"
shift 2
scenes=("$@")
if [ "${#scenes[@]}" -eq 0 ]; then
  scenes=(data/ring-10-500.txt data/nadir-16-300.txt)
  ladybug=../shared/data/bal/problem-49-7776-pre.txt
  [ -f "$ladybug" ] && scenes+=("$ladybug")
fi
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
parameterizations=(se3_chart se3 se3_quat se3_decoupled quat quat_manifold ypr angle_axis_autodiff)
runs=0
failures=0
run_pair() {  # name, args...
  local name="$1"
  shift
  local rc_old=0 rc_new=0
  "$old" "$@" --output="$work/old.txt" --report="$work/old.json" --progress=false \
    >"$work/old.log" 2>&1 || rc_old=$?
  "$new" "$@" --output="$work/new.txt" --report="$work/new.json" --progress=false \
    >"$work/new.log" 2>&1 || rc_new=$?
  runs=$((runs + 1))
  if [ "$rc_old" != "$rc_new" ]; then
    echo "DIFFER $name: exit status $rc_old vs $rc_new"
    failures=$((failures + 1))
    return
  fi
  if [ -f "$work/old.txt" ] && ! cmp -s "$work/old.txt" "$work/new.txt"; then
    echo "DIFFER $name: solved files differ"
    failures=$((failures + 1))
    return
  fi
  for key in initial_cost final_cost iterations; do
    a=$(grep -o "\"$key\": *[^,}]*" "$work/old.json" | head -1 || true)
    b=$(grep -o "\"$key\": *[^,}]*" "$work/new.json" | head -1 || true)
    if [ "$a" != "$b" ]; then
      echo "DIFFER $name: report $a vs $b"
      failures=$((failures + 1))
      return
    fi
  done
  echo "same   $name (exit $rc_old)"
  rm -f "$work"/old.* "$work"/new.*
}
for scene in "${scenes[@]}"; do
  for p in "${parameterizations[@]}"; do
    for convention in world-to-camera camera-pose; do
      for block in joint split; do
        run_pair "$(basename "$scene") $p $convention $block" --input="$scene" \
          --parameterization="$p" --convention="$convention" --camera_block="$block"
      done
    done
  done
  for p in se3_chart se3 se3_decoupled; do
    run_pair "$(basename "$scene") $p pinhole" --input="$scene" --parameterization="$p" \
      --camera_model=pinhole
  done
done
echo "check_identical_outputs: $runs runs, $failures differ"
[ "$failures" -eq 0 ]
