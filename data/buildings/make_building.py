#!/usr/bin/env python3
"""Generates building scenes for lightwell: floors of offices along a corridor, with door
openings to the corridor, window openings in the facades, a desk per office, ceiling
luminaires (emitter panels or point sources), and a work-plane grid per office.

Every wall has a thickness, so each side is its own surface facing its own room, and the
openings have reveals. Openings are open: light leaves through windows, and passes
between offices and the corridor through doors. Coordinates: metres, x along the
corridor, y up, z across it.

    python3 data/buildings/make_building.py OUT_DIR [--floors F] [--offices N]
        [--max-edge M] [--luminaires panel|point] [--per-office K] [--seed S]
        [--wall-reflectance R] [--floor-reflectance R] [--ceiling-reflectance R]

writes OUT_DIR/building.obj, building.mtl and scene.json. `--offices` is per side of the
corridor, per floor. The seed varies desk positions and the luminaire flux (±10 %), as a
real building's rooms differ. Sizes: one floor of 2 × 1 offices at --max-edge 0.5 is about
5,000 patches; 2 × 8 offices at --max-edge 0.42 about 52,000; at 0.3 about 100,000.
"""
import argparse
import json
import math
import os
import random
import sys

here = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(here, "..", "tools"))
from objwriter import ObjWriter, axis_box, rect_with_holes  # noqa: E402

OFFICE_W, OFFICE_D, STOREY_H = 4.0, 5.0, 3.0   # office width along x, depth along z, clear height (m)
CORRIDOR_D = 2.0                                # corridor width (m)
WALL_T, SLAB_T = 0.15, 0.3                      # wall and floor-slab thickness (m)
DOOR_W, DOOR_H = 1.0, 2.1
WINDOW_W, WINDOW_SILL, WINDOW_HEAD = 2.4, 0.9, 2.4
DESK_W, DESK_D, DESK_H = 1.6, 0.8, 0.75
PANEL = 0.6                                     # luminaire panel side (m)
FLUX_PER_LUMINAIRE_LM = 3400.0
WORK_PLANE_Y, BORDER = 0.8, 0.5


def grid_counts(length):
    """EN 12464-1 grid spacing p = 0.2 · 5^log10(d), points per side = ceil(d / p)."""
    p = 0.2 * 5 ** math.log10(length)
    return max(1, math.ceil(length / p))


def wall_face(w, group, material, axis, plane, u_range, y_range, holes, facing):
    """A wall face in the plane axis = plane ('x' or 'z'), spanning u (the other horizontal
    axis) and y, minus rectangular openings (u0, u1, y0, y1)."""
    for (u0, u1, y0, y1) in rect_with_holes((u_range[0], u_range[1], y_range[0], y_range[1]), holes):
        if axis == "z":
            poly = [[u0, y0, plane], [u1, y0, plane], [u1, y1, plane], [u0, y1, plane]]
        else:
            poly = [[plane, y0, u0], [plane, y0, u1], [plane, y1, u1], [plane, y1, u0]]
        w.polygon(group, material, poly, facing)


def reveal(w, group, material, z0, z1, u0, u1, y0, y1):
    """The faces lining an opening (x in [u0, u1], y in [y0, y1]) through a wall that spans
    z0 < z < z1, each facing into the opening; no sill face for a door (y0 on the floor)."""
    w.polygon(group, material, [[u0, y0, z0], [u0, y0, z1], [u0, y1, z1], [u0, y1, z0]], [1, 0, 0])
    w.polygon(group, material, [[u1, y0, z0], [u1, y0, z1], [u1, y1, z1], [u1, y1, z0]], [-1, 0, 0])
    w.polygon(group, material, [[u0, y1, z0], [u1, y1, z0], [u1, y1, z1], [u0, y1, z1]], [0, -1, 0])
    if group.endswith("window_reveal"):
        w.polygon(group, material, [[u0, y0, z0], [u1, y0, z0], [u1, y0, z1], [u0, y0, z1]], [0, 1, 0])


def office(w, rng, args, name, x0, x1, y0, z0, z1, side, lights, grids):
    """One office: floor, ceiling with luminaires, walls, window, desk and grid. `side` is
    -1 for the south row (facade at z0) and +1 for the north row (facade at z1). Returns the
    door opening (x0, x1, y0, y1) in its corridor wall, and the panels' total area (m²)."""
    y1 = y0 + STOREY_H
    w.polygon(name + "_floor", "floor", [[x0, y0, z0], [x1, y0, z0], [x1, y0, z1], [x0, y0, z1]], [0, 1, 0])
    k = args.per_office
    cols = max(1, round(math.sqrt(k * (x1 - x0) / (z1 - z0))))
    rows = max(1, math.ceil(k / cols))
    spots = [(x0 + (x1 - x0) * (c + 0.5) / cols, z0 + (z1 - z0) * (r + 0.5) / rows)
             for r in range(rows) for c in range(cols)][:k]
    holes, panel_area = [], 0.0
    for j, (cx, cz) in enumerate(spots):
        flux = FLUX_PER_LUMINAIRE_LM * rng.uniform(0.9, 1.1)
        if args.luminaires == "panel":
            holes.append((cx - PANEL / 2, cx + PANEL / 2, cz - PANEL / 2, cz + PANEL / 2, flux))
        else:
            lights.append({"name": "%s_luminaire%d" % (name, j),
                           "position_m": [round(cx, 4), round(y1 - 0.05, 4), round(cz, 4)],
                           "flux_lm": round(flux, 1), "distribution": "lambertian", "axis": [0, -1, 0]})
    for (a0, a1, b0, b1) in rect_with_holes((x0, x1, z0, z1), [h[:4] for h in holes]):
        w.polygon(name + "_ceiling", "ceiling", [[a0, y1, b0], [a1, y1, b0], [a1, y1, b1], [a0, y1, b1]], [0, -1, 0])
    for j, (a0, a1, b0, b1, flux) in enumerate(holes):
        # Each panel its own material, so that its flux is its own.
        mat = "%s_panel%d" % (name, j)
        w.material(mat, (0.75, 0.75, 0.75))
        w.polygon(mat, mat, [[a0, y1, b0], [a1, y1, b0], [a1, y1, b1], [a0, y1, b1]], [0, -1, 0])
        panel_area += (a1 - a0) * (b1 - b0)
        w.panel_flux[mat] = flux
    w.polygon(name + "_wall", "wall", [[x0, y0, z0], [x0, y0, z1], [x0, y1, z1], [x0, y1, z0]], [1, 0, 0])
    w.polygon(name + "_wall", "wall", [[x1, y0, z0], [x1, y0, z1], [x1, y1, z1], [x1, y1, z0]], [-1, 0, 0])
    wx0 = (x0 + x1) / 2 - WINDOW_W / 2
    window = (wx0, wx0 + WINDOW_W, y0 + WINDOW_SILL, y0 + WINDOW_HEAD)
    dx0 = x0 + 0.3 + rng.uniform(0, 0.4)
    door = (dx0, dx0 + DOOR_W, y0, y0 + DOOR_H)
    facade_z, corridor_z = (z0, z1) if side < 0 else (z1, z0)
    inward = 1 if side < 0 else -1
    wall_face(w, name + "_facade", "wall", "z", facade_z, (x0, x1), (y0, y1), [window], [0, 0, inward])
    wall_face(w, name + "_wall", "wall", "z", corridor_z, (x0, x1), (y0, y1), [door], [0, 0, -inward])
    rz = (facade_z - WALL_T, facade_z) if side < 0 else (facade_z, facade_z + WALL_T)
    reveal(w, name + "_window_reveal", "reveal", rz[0], rz[1], *window)
    dxc = (x0 + x1) / 2 + rng.uniform(-0.6, 0.6)
    dzc = facade_z + inward * 1.6 + rng.uniform(-0.3, 0.3)
    axis_box(w, name + "_desk", "desk", dxc - DESK_W / 2, dxc + DESK_W / 2, y0, y0 + DESK_H,
             dzc - DESK_D / 2, dzc + DESK_D / 2)
    gx, gz = (x1 - x0) - 2 * BORDER, (z1 - z0) - 2 * BORDER
    grids.append({"name": name, "origin_m": [round(x0 + BORDER, 4), round(y0 + WORK_PLANE_Y, 4), round(z0 + BORDER, 4)],
                  "u_m": [round(gx, 4), 0, 0], "v_m": [0, 0, round(gz, 4)],
                  "counts": [grid_counts(gx), grid_counts(gz)], "normal": [0, 1, 0]})
    return door, panel_area


def build(args):
    rng = random.Random(args.seed)
    w = ObjWriter()
    w.panel_flux = {}
    w.material("wall", [args.wall_reflectance * c for c in (1.0, 0.97, 0.9)])
    w.material("floor", [args.floor_reflectance * c for c in (1.0, 0.92, 0.8)])
    w.material("ceiling", [args.ceiling_reflectance] * 3)
    w.material("desk", (0.58, 0.46, 0.33))
    w.material("reveal", [args.wall_reflectance * 0.9] * 3)
    n = args.offices
    length = n * OFFICE_W
    # Across the corridor (z): south offices, wall, corridor, wall, north offices.
    z_s1 = OFFICE_D
    z_c0, z_c1 = z_s1 + WALL_T, z_s1 + WALL_T + CORRIDOR_D
    z_n0, z_n1 = z_c1 + WALL_T, z_c1 + WALL_T + OFFICE_D
    grids, views, lights = [], [], []
    for f in range(args.floors):
        y0 = f * (STOREY_H + SLAB_T)
        y1 = y0 + STOREY_H
        tag = "f%d" % f
        doors = {-1: [], 1: []}
        for i in range(n):
            x0 = i * OFFICE_W + (WALL_T / 2 if i > 0 else 0.0)
            x1 = (i + 1) * OFFICE_W - (WALL_T / 2 if i < n - 1 else 0.0)
            for side, (z0, z1) in ((-1, (0.0, z_s1)), (1, (z_n0, z_n1))):
                door, _ = office(w, rng, args, "%s_%s%02d" % (tag, "s" if side < 0 else "n", i),
                                 x0, x1, y0, z0, z1, side, lights, grids)
                doors[side].append(door)
        c = tag + "_corridor"
        w.polygon(c + "_floor", "floor", [[0, y0, z_c0], [length, y0, z_c0], [length, y0, z_c1], [0, y0, z_c1]],
                  [0, 1, 0])
        w.polygon(c + "_ceiling", "ceiling", [[0, y1, z_c0], [length, y1, z_c0], [length, y1, z_c1], [0, y1, z_c1]],
                  [0, -1, 0])
        for xe, facing in ((0.0, [1, 0, 0]), (length, [-1, 0, 0])):
            w.polygon(c + "_wall", "wall", [[xe, y0, z_c0], [xe, y0, z_c1], [xe, y1, z_c1], [xe, y1, z_c0]], facing)
        for side, plane, facing, thickness in ((-1, z_c0, [0, 0, 1], (z_s1, z_c0)), (1, z_c1, [0, 0, -1], (z_c1, z_n0))):
            wall_face(w, c + "_wall", "wall", "z", plane, (0.0, length), (y0, y1), doors[side], facing)
            for d in doors[side]:
                reveal(w, c + "_door_reveal", "reveal", thickness[0], thickness[1], *d)
        views.append({"name": tag + "_corridor", "eye_m": [0.6, y0 + 1.6, (z_c0 + z_c1) / 2],
                      "look_at_m": [length, y0 + 1.4, (z_c0 + z_c1) / 2], "up": [0, 1, 0], "vfov_deg": 60,
                      "size": [768, 432], "spp": 4})
        views.append({"name": tag + "_office", "eye_m": [0.4, y0 + 1.6, z_s1 - 0.4],
                      "look_at_m": [OFFICE_W - 0.5, y0 + 1.0, 0.8], "up": [0, 1, 0], "vfov_deg": 65,
                      "size": [768, 512], "spp": 4})
    return w, grids, views, lights


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("out_dir")
    ap.add_argument("--floors", type=int, default=1)
    ap.add_argument("--offices", type=int, default=1, help="offices per side of the corridor, per floor")
    ap.add_argument("--max-edge", type=float, default=0.25, help="meshing: maximum patch edge (m)")
    ap.add_argument("--luminaires", choices=("panel", "point"), default="panel")
    ap.add_argument("--per-office", type=int, default=2, help="luminaires per office")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--wall-reflectance", type=float, default=0.6)
    ap.add_argument("--floor-reflectance", type=float, default=0.25)
    ap.add_argument("--ceiling-reflectance", type=float, default=0.8)
    ap.add_argument("--name", default=None)
    args = ap.parse_args()
    for r in (args.wall_reflectance, args.floor_reflectance, args.ceiling_reflectance):
        if not 0 <= r < 1:
            ap.error("reflectances must lie in [0, 1)")
    if args.floors < 1 or args.offices < 1 or args.per_office < 1 or args.max_edge <= 0:
        ap.error("floors, offices and per-office must be at least 1, and max-edge positive")
    w, grids, views, lights = build(args)
    os.makedirs(args.out_dir, exist_ok=True)
    name = args.name or "building-%df-%do-%s" % (args.floors, args.offices, args.luminaires)
    w.write(os.path.join(args.out_dir, "building.obj"), "building.mtl",
            "A generated building: %d floor(s) of 2 x %d offices along a corridor.\n"
            "Made by data/buildings/make_building.py (seed %d). Units: metres." % (args.floors, args.offices, args.seed))
    materials = {m: {"emission_flux_lm": round(f, 1), "emission_color": [1.0, 0.95, 0.88]}
                 for m, f in sorted(w.panel_flux.items())}
    scene = {"name": name,
             "comment": "Generated by make_building.py %s" % " ".join(sys.argv[1:]),
             "geometry": [{"file": "building.obj"}],
             "materials": materials, "lights": lights, "grids": grids, "views": views,
             "meshing": {"max_edge_m": args.max_edge},
             "solver": {"method": "auto", "rays_per_pair": 16, "seed": args.seed}}
    if not lights:
        del scene["lights"]
    with open(os.path.join(args.out_dir, "scene.json"), "w") as fh:
        json.dump(scene, fh, indent=1)
        fh.write("\n")


if __name__ == "__main__":
    main()
