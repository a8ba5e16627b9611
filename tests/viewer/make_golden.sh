#!/usr/bin/env bash
# Regenerates the render tests' golden references on purpose (tests/viewer/golden/):
#   - the baked solutions they render from (a coarse solve, max edge 0.1 m), so that the
#     golden test checks the render pass alone, whatever the solver does later;
#   - the reference images: 64 x 64, 4 spp, from those solutions.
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
  "$bin" -q render "$out/$scene.lwb" --size 64 64 --spp 4 -o "$out/$scene.exr" -o "$tmp/$scene.png" > /dev/null
done
"$bin" -q render "$out/cornell-box.lwb" --size 64 64 --spp 4 --final-gather -o "$out/cornell-box-final-gather.exr" > /dev/null
ls -l "$out"
