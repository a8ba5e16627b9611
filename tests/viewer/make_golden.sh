#!/usr/bin/env bash
# Regenerates the render tests' golden references on purpose (tests/viewer/golden/):
#   - the baked solutions they render from (a coarse solve, max edge 0.1 m), so that the
#     golden test checks the render pass alone, whatever the solver does later;
#   - the reference images: 64 x 64, 4 spp, from those solutions;
#   - the Cornell Box's floor grid, its isolux plan (800 px) and a 320 x 320 false-colour
#     picture with its legend, for the plan tests.
# Run it after a deliberate change to the render pass (or to the baked file format), look
# at the images, and commit them with the change:
#   tests/viewer/make_golden.sh [BUILD_DIR]      (default: build)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
build="${1:-$root/build}"
bin="$build/bin/lightwell"
out="$root/tests/viewer/golden"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
mkdir -p "$out"
for scene in cornell-box cornell-box-specular; do
  "$bin" -q solve "$root/data/$scene/scene.json" --max-edge 0.1 -o "$tmp/$scene" > /dev/null
  cp "$tmp/$scene/solution.lwb" "$out/$scene.lwb"
  [ "$scene" = cornell-box ] && cp "$tmp/$scene/grids/floor.csv" "$out/$scene-floor.csv"
  "$bin" -q render "$out/$scene.lwb" --size 64 64 --spp 4 -o "$out/$scene.exr" -o "$tmp/$scene.png" > /dev/null
done
"$bin" -q render "$out/cornell-box.lwb" --size 64 64 --spp 4 --final-gather -o "$out/cornell-box-final-gather.exr" > /dev/null
# The plan and the false-colour legend (tests/viewer/plan_test.cpp): from the files above.
mkdir -p "$tmp/plan/grids"
cp "$out/cornell-box.lwb" "$tmp/plan/solution.lwb"
cp "$out/cornell-box-floor.csv" "$tmp/plan/grids/floor.csv"
"$bin" -q plot "$tmp/plan" --grid floor --width 800 -o "$out/cornell-box-floor-plan.png" > /dev/null
"$bin" -q render "$out/cornell-box.lwb" --size 320 320 --spp 1 --false-color lux -o "$out/cornell-box-false-colour-lux.png" > /dev/null
ls -l "$out"
