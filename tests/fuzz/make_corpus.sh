#!/usr/bin/env bash
# Writes the fuzz targets' seed corpora into tests/fuzz/corpus/<target>/ from the bundled
# data and the tests' fixtures (docs/hardening.md). The campaigns (scripts/fuzz) add what
# they find that reaches new code. Needs a built lightwell (for the small .lwb seeds).
# Usage: tests/fuzz/make_corpus.sh [BUILD_DIR]
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
build="${1:-$root/build}"
c="$root/tests/fuzz/corpus"
seed() {  # seed TARGET FILE...: copies each under its own name, prefixed with its folder
  local t="$1"; shift
  mkdir -p "$c/$t"
  for f in "$@"; do cp "$f" "$c/$t/seed-$(basename "$(dirname "$f")")-$(basename "$f")"; done
}
cd "$root"
seed obj data/*/*.obj tests/meshing/assimp/box.obj
seed mtl data/*/*.mtl tests/meshing/assimp/box.mtl
seed gltf tests/meshing/assimp/*.gltf tests/meshing/assimp/*.glb
seed scene data/office/scene.json data/cornell-box/scene.json data/cie171-tc58/scene.json
seed hbjson tests/models/model_complete_office_floor.hbjson
seed ies data/buildings/variants/office-point/luminaires/downlight.ies tests/reference/photometry/analytic/*_{full,h180,q90,single}.ies \
  tests/reference/photometry/analytic/lamb_tilt_*.ies tests/reference/photometry/real/*.ies
seed ldt data/office/luminaires/panel.ldt tests/reference/photometry/analytic/*_isym[0-4].ldt tests/reference/photometry/real/*.ldt
python3 - "$c" <<'PY'
import json, os, struct, sys
c = sys.argv[1]
def put(t, name, data):
    os.makedirs(os.path.join(c, t), exist_ok=True)
    with open(os.path.join(c, t, name), "wb") as f:
        f.write(data if isinstance(data, bytes) else data.encode())
# PLY (ASCII and binary little-endian) and OFF: a unit box, quads and a triangle fan.
box_v = [(0,0,0),(1,0,0),(1,1,0),(0,1,0),(0,0,1),(1,0,1),(1,1,1),(0,1,1)]
box_f = [(0,3,2,1),(4,5,6,7),(0,1,5,4),(1,2,6,5),(2,3,7,6),(3,0,4,7)]
ply = "ply\nformat ascii 1.0\ncomment a unit box\nelement vertex 8\nproperty float x\nproperty float y\nproperty float z\n" \
      "element face 6\nproperty list uchar int vertex_indices\nend_header\n"
ply += "".join("%g %g %g\n" % v for v in box_v) + "".join("4 %d %d %d %d\n" % f for f in box_f)
put("ply", "seed-box-ascii.ply", ply)
b = b"ply\nformat binary_little_endian 1.0\nelement vertex 8\nproperty float x\nproperty float y\nproperty float z\n" \
    b"element face 6\nproperty list uchar int vertex_indices\nend_header\n"
b += b"".join(struct.pack("<3f", *v) for v in box_v) + b"".join(struct.pack("<B4i", 4, *f) for f in box_f)
put("ply", "seed-box-binary.ply", b)
off = "OFF\n# a unit box\n8 6 0\n" + "".join("%g %g %g\n" % v for v in box_v) + "".join("4 %d %d %d %d\n" % f for f in box_f)
put("off", "seed-box.off", off)
put("off", "seed-fan.off", "OFF\n5 1 0\n0 0 0\n2 0 0\n3 1 0\n1 2 0\n-1 1 0\n5 0 1 2 3 4\n")
# A Honeybee model of one room, cut from the office floor sample.
m = json.load(open("tests/models/model_complete_office_floor.hbjson"))
m["rooms"] = m["rooms"][:1]
for k in ("orphaned_shades", "orphaned_apertures", "orphaned_doors", "orphaned_faces"):
    m.pop(k, None)
put("hbjson", "seed-one-room.hbjson", json.dumps(m))
# Batch manifests of the scenes the targets put beside them (office.json, cornell.json).
put("manifest", "seed-variants.json", json.dumps({"scenes": [
    {"name": "office", "scene": "office.json"},
    {"name": "office-dark", "scene": "office.json", "overrides": {"materials": {"wall": {"diffuse": [0.3, 0.3, 0.3]}}}},
    {"name": "office-seed", "scene": "office.json", "overrides": {"solver": {"seed": 7}, "meshing": {"max_edge_m": 0.8}}},
    {"name": "cornell", "scene": "cornell.json", "render": ["camera"]},
    {"name": "cornell-lights", "scene": "cornell.json", "overrides": {"lights": [
        {"name": "bulb", "position_m": [0.27, 0.5, 0.27], "flux_lm": 100}]}}]}, indent=1))
put("manifest", "seed-one.json", '{"scenes": [{"scene": "cornell.json"}]}')
# Weather: one day's hours behind the real header (scripts/fuzz adds the bundled year).
lines = open("data/weather/tmy_45.000_8.000_2005_2016.epw").read().splitlines(True)
put("epw", "seed-one-day.epw", "".join(lines[:8 + 24]))
PY
# Baked solutions: the cube at two coarse meshes, and the Cornell Box's golden.
tmp="$(mktemp -d)"; trap 'rm -rf "$tmp"' EXIT
for e in 2 1; do
  "$build/bin/lightwell" --quiet solve data/cie171-tc58/scene.json --max-edge "$e" -o "$tmp/cube-$e" >/dev/null
  mkdir -p "$c/lwb"; cp "$tmp/cube-$e/solution.lwb" "$c/lwb/seed-cube-$e.lwb"
done
"$build/bin/lightwell" --quiet solve data/cornell-box/scene.json --max-edge 0.2 -o "$tmp/cornell" >/dev/null
cp "$tmp/cornell/solution.lwb" "$c/lwb/seed-cornell-coarse.lwb"
du -sh "$c"/*
