#!/usr/bin/env python3
"""Generates building scenes for lightwell: floors of offices along corridors, with door
openings to the corridor, window openings in the facades, a desk per office, ceiling
luminaires (photometric recessed panels or downlights, or emissive panels), a work-plane
grid per office, and, in a building of several floors, a stairwell that joins them.

Every wall has a thickness, so each side is its own surface facing its own room, and the
openings have reveals. Openings are open: light leaves through windows, and passes
between offices and the corridor through doors. Coordinates: metres, x along the
corridors, y up, z across them (with --up z: the same building turned +90 deg about x,
(x, y, z) -> (x, -z, y), z up, and the scene's "up" says so).

    python3 data/buildings/make_building.py OUT_DIR [--floors F] [--offices N]
        [--corridors K] [--max-edge M] [--luminaires panel|point|emissive] [--per-office K]
        [--seed S] [--wall-reflectance R] [--floor-reflectance R] [--ceiling-reflectance R]
        [--up y|z]

writes OUT_DIR/building.obj, building.mtl and scene.json, and the luminaires' photometric
file, OUT_DIR/luminaires/panel.ldt or downlight.ies. `--offices` is per side of each
corridor, per floor. `--corridors K` puts K double-loaded corridors side by side along z
(2K rows of offices; the rows between two corridors back onto each other and have no
windows), joined at their east ends by a cross corridor. With `--floors F` > 1 a stairwell
at the east end (beside the corridor, or the cross corridor) joins the floors: an open
doorway from the corridor on every floor, a floor landing per floor, and a half-turn
stair per storey (two flights of 9 risers of 0.183 m and 8 treads of 0.28 m around a
half landing, built of step blocks one riser thick), inside walls that rise through all
the floors. The well is one tall space, open between the floors, so light passes between
them through it; the slabs between floors are otherwise closed (each office and corridor
has its floor and, below it, the ceiling of the floor beneath). The seed varies desk
positions and the luminaire flux (±10 %), as a real building's rooms differ.

Luminaires: `--per-office K` of them in each office's ceiling, on a grid of
cols = round(sqrt(K w / d)) by rows = ceil(K / cols) cells over the office (w by d), one
at the centre of each of the first K cells. Each office draws one flux factor u in
[0.9, 1.1] per luminaire from the seed (the photometric luminaires of an office all take
its first u, so that they form one array). The luminaires' photometry is written from
closed forms by data/tools/luminaires.py (its docstring has them):

- `panel` (the default): recessed opal panels, luminaires/panel.ldt (EULUMDAT, Isym 4,
  I = I0 cos(gamma), a 4000 lm lamp set, LOR 85 %, luminous area 0.6 x 0.6 m), an
  office's luminaires one `count` [cols, rows] array of `flux_lm` 4000 u (3400 u lm of
  light a luminaire), 1 mm below the ceiling under a 0.6 x 0.6 m opal diffuser cut into
  it (material "panel", reflectance 0.75, not emissive); colour [1, 0.95, 0.88], as the
  emissive panels'.
- `point`: recessed downlights, luminaires/downlight.ies (IES LM-63-2002, I = I0 cos^4
  (gamma) to 70 deg, a 2000 lm lamp, LOR 85 %, a 0.2 m disc opening), an office's
  luminaires one `count` array of `flux_lm` 4000 u (3400 u lm a luminaire), 1 mm below an
  unbroken ceiling; white.
- `emissive`: the panels as emissive polygons, each of its own material ("<office>_panel<j>")
  of `emission_flux_lm` 3400 u, its own u: the lights of the older scenes.

An array's first luminaire is the office's north-west one (least x, greatest z), its rows
along c0 = +x and c90 = c0 x axis = -z (axis = -y, the nadir); a K that leaves cells empty
gives one light entry a luminaire instead. The default `panel` and `emissive` scenes have
the same geometry (the same faces and surfaces; only the diffusers' material differs), and
all three emit 3400 u lm a luminaire.

Sizes (`lightwell mesh` patches): one floor of 2 × 1 offices at --max-edge 0.5 is about
5,000; 2 × 8 offices at 0.42 about 52,000, at 0.3 about 100,000, at 0.25 about 144,000;
3 floors × 2 × 4 offices at 0.5 about 61,000; 10 floors × 2 × 8 offices at 0.25 about
1,500,000, and with --corridors 2 (4 × 8 offices a floor) about 3,080,000.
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
import luminaires  # noqa: E402

OFFICE_W, OFFICE_D, STOREY_H = 4.0, 5.0, 3.0   # office width along x, depth along z, clear height (m)
CORRIDOR_D = 2.0                                # corridor width (m)
WALL_T, SLAB_T = 0.15, 0.3                      # wall and floor-slab thickness (m)
DOOR_W, DOOR_H = 1.0, 2.1
WINDOW_W, WINDOW_SILL, WINDOW_HEAD = 2.4, 0.9, 2.4
DESK_W, DESK_D, DESK_H = 1.6, 0.8, 0.75
PANEL = luminaires.PANEL_SIDE_M                 # luminaire panel side (m)
FLUX_PER_LUMINAIRE_LM = 3400.0                  # light out of a luminaire, before the seed's factor
LAMP_FLUX_LM = FLUX_PER_LUMINAIRE_LM / luminaires.LOR   # the photometric luminaires' rated lamp lumens
RECESS = 0.001                                  # photometric luminaires sit this far below the ceiling (m)
PHOTOMETRY = {"panel": "luminaires/panel.ldt", "point": "luminaires/downlight.ies"}
PANEL_COLOR = (1.0, 0.95, 0.88)                 # the panels' light, photometric or emissive
WORK_PLANE_Y, BORDER = 0.8, 0.5
# The stairwell: per storey (STOREY_H + SLAB_T) 2 flights of STEPS risers around a half
# landing; flights FLIGHT_W wide either side of an open well WELL_GAP wide.
STEPS, TREAD = 9, 0.28
FLIGHT_W, WELL_GAP, LANDING_D = 1.2, 0.5, 1.3
STAIR_DOOR_W = 1.2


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


def reveal_x(w, group, material, x0, x1, z0, z1, y0, y1):
    """The faces lining a doorway (z in [z0, z1], y in [y0, y1]) through a wall that spans
    x0 < x < x1, each facing into the opening, with its sill (a threshold at floor level)."""
    w.polygon(group, material, [[x0, y0, z0], [x1, y0, z0], [x1, y1, z0], [x0, y1, z0]], [0, 0, 1])
    w.polygon(group, material, [[x0, y0, z1], [x1, y0, z1], [x1, y1, z1], [x0, y1, z1]], [0, 0, -1])
    w.polygon(group, material, [[x0, y1, z0], [x1, y1, z0], [x1, y1, z1], [x0, y1, z1]], [0, -1, 0])
    w.polygon(group, material, [[x0, y0, z0], [x1, y0, z0], [x1, y0, z1], [x0, y0, z1]], [0, 1, 0])


def box_faces(w, group, material, x0, x1, y0, y1, z0, z1, skip=()):
    """The faces of a box facing out, but for those named in `skip` ("x0", "y1", ...), which
    lie against something else (a wall, the floor)."""
    faces = {"x0": ([[x0, y0, z0], [x0, y0, z1], [x0, y1, z1], [x0, y1, z0]], [-1, 0, 0]),
             "x1": ([[x1, y0, z0], [x1, y0, z1], [x1, y1, z1], [x1, y1, z0]], [1, 0, 0]),
             "y0": ([[x0, y0, z0], [x1, y0, z0], [x1, y0, z1], [x0, y0, z1]], [0, -1, 0]),
             "y1": ([[x0, y1, z0], [x1, y1, z0], [x1, y1, z1], [x0, y1, z1]], [0, 1, 0]),
             "z0": ([[x0, y0, z0], [x1, y0, z0], [x1, y1, z0], [x0, y1, z0]], [0, 0, -1]),
             "z1": ([[x0, y0, z1], [x1, y0, z1], [x1, y1, z1], [x0, y1, z1]], [0, 0, 1])}
    for key in ("y1", "y0", "x0", "x1", "z0", "z1"):
        if key not in skip:
            w.polygon(group, material, *faces[key])


def stairwell(w, floors, sx0, zc, views):
    """The stairwell east of x = sx0, centred on z = zc, through `floors` floors (see the
    module's docstring), and a view up it. Its doorway on every floor (z within
    STAIR_DOOR_W / 2 of zc, DOOR_H high) opens through the wall west of sx0: the caller
    writes that wall's other face with the openings; this writes their reveals."""
    pitch = STOREY_H + SLAB_T
    r = pitch / (2 * STEPS)
    a = sx0 + LANDING_D                               # where the flights start
    xs = [a + k * TREAD for k in range(STEPS)]        # a .. b: the flights' step edges
    b = xs[-1]
    sx1 = b + LANDING_D
    width = 2 * FLIGHT_W + WELL_GAP
    sz0, sz1 = zc - width / 2, zc + width / 2
    south, north = (sz0, sz0 + FLIGHT_W), (sz1 - FLIGHT_W, sz1)
    top = (floors - 1) * pitch + STOREY_H
    door = (zc - STAIR_DOOR_W / 2, zc + STAIR_DOOR_W / 2)
    holes = {"x0": [], "x1": [], "z0": [], "z1": []}  # wall contacts and doorways, in (u, y)
    for f in range(floors):
        y = f * pitch
        reveal_x(w, "stair_doorway_reveal", "reveal", sx0 - WALL_T, sx0, door[0], door[1], y, y + DOOR_H)
        holes["x0"].append((door[0], door[1], y, y + DOOR_H))
        if f > 0:  # the floor landing, a slab one riser thick against three walls
            box_faces(w, "stair_f%d_landing" % f, "stair", sx0, a, y - r, y, sz0, sz1, skip=("x0", "z0", "z1"))
            holes["x0"].append((sz0, sz1, y - r, y))
            holes["z0"].append((sx0, a, y - r, y))
            holes["z1"].append((sx0, a, y - r, y))
        if f == floors - 1:
            break
        g, yh = "stair_s%d" % f, y + STEPS * r  # the storey's flights and half landing
        for k in range(STEPS - 1):  # flight 1 rises east along the south wall
            box_faces(w, g, "stair", xs[k], xs[k + 1], y + k * r, y + (k + 1) * r, *south,
                      skip=("z0", "y0") if f == 0 and k == 0 else ("z0",))
            holes["z0"].append((xs[k], xs[k + 1], y + k * r, y + (k + 1) * r))
        box_faces(w, g, "stair", b, sx1, yh - r, yh, sz0, sz1, skip=("x1", "z0", "z1"))
        holes["x1"].append((sz0, sz1, yh - r, yh))
        holes["z0"].append((b, sx1, yh - r, yh))
        holes["z1"].append((b, sx1, yh - r, yh))
        for k in range(STEPS - 1):  # flight 2 rises west along the north wall
            x0, x1 = xs[STEPS - 2 - k], xs[STEPS - 1 - k]
            box_faces(w, g, "stair", x0, x1, yh + k * r, yh + (k + 1) * r, *north, skip=("z1",))
            holes["z1"].append((x0, x1, yh + k * r, yh + (k + 1) * r))
    wall_face(w, "stair_wall", "wall", "x", sx0, (sz0, sz1), (0.0, top), holes["x0"], [1, 0, 0])
    wall_face(w, "stair_wall", "wall", "x", sx1, (sz0, sz1), (0.0, top), holes["x1"], [-1, 0, 0])
    wall_face(w, "stair_wall", "wall", "z", sz0, (sx0, sx1), (0.0, top), holes["z0"], [0, 0, 1])
    wall_face(w, "stair_wall", "wall", "z", sz1, (sx0, sx1), (0.0, top), holes["z1"], [0, 0, -1])
    for (u0, u1, v0, v1) in rect_with_holes((sx0, sx1, sz0, sz1), [(xs[0], xs[1], south[0], south[1])]):
        w.polygon("stair_floor", "floor", [[u0, 0.0, v0], [u1, 0.0, v0], [u1, 0.0, v1], [u0, 0.0, v1]], [0, 1, 0])
    w.polygon("stair_ceiling", "ceiling", [[sx0, top, sz0], [sx1, top, sz0], [sx1, top, sz1], [sx0, top, sz1]],
              [0, -1, 0])
    views.append({"name": "stairwell_up", "eye_m": [round((a + b) / 2, 4), 1.0, round(zc, 4)],
                  "look_at_m": [round((a + b) / 2 + 0.3, 4), round(top, 4), round(zc, 4)], "up": [1, 0, 0],
                  "vfov_deg": 80, "size": [512, 768], "spp": 4})


def photometric_lights(name, kind, spots, cols, rows, x0, x1, z0, z1, y, flux_lm):
    """The light entries of an office's photometric luminaires (`kind` "panel" or "point")
    at height y: one `count` [cols, rows] array from the north-west luminaire, rows along
    c0 = +x and c90 = -z, if the luminaires fill the grid; else one entry a luminaire."""
    def light(name, x, z, **array):
        entry = {"name": name, "photometry": PHOTOMETRY[kind], "position_m": [round(x, 4), round(y, 4), round(z, 4)],
                 "axis": [0, -1, 0], "c0": [1, 0, 0], "flux_lm": round(flux_lm, 1)}
        if kind == "panel":
            entry["color"] = list(PANEL_COLOR)
        return dict(entry, **array)

    if len(spots) > 1 and len(spots) == cols * rows:
        return [light(name + "_luminaires", x0 + (x1 - x0) * 0.5 / cols, z0 + (z1 - z0) * (rows - 0.5) / rows,
                      count=[cols, rows], spacing_m=[round((x1 - x0) / cols, 4), round((z1 - z0) / rows, 4)])]
    return [light("%s_luminaire%d" % (name, j), cx, cz) for j, (cx, cz) in enumerate(spots)]


def office(w, rng, args, name, x0, x1, y0, z0, z1, side, lights, grids, facade=True):
    """One office: floor, ceiling with luminaires, walls, window, desk and grid. `side` is
    -1 for the south row (facade at z0) and +1 for the north row (facade at z1). Without a
    `facade` (a row backing onto another), that wall has no window. Returns the door opening
    (x0, x1, y0, y1) in its corridor wall, and the panels' total area (m²)."""
    y1 = y0 + STOREY_H
    w.polygon(name + "_floor", "floor", [[x0, y0, z0], [x1, y0, z0], [x1, y0, z1], [x0, y0, z1]], [0, 1, 0])
    k = args.per_office
    cols = max(1, round(math.sqrt(k * (x1 - x0) / (z1 - z0))))
    rows = max(1, math.ceil(k / cols))
    spots = [(x0 + (x1 - x0) * (c + 0.5) / cols, z0 + (z1 - z0) * (r + 0.5) / rows)
             for r in range(rows) for c in range(cols)][:k]
    factors = [rng.uniform(0.9, 1.1) for _ in spots]  # one draw a luminaire, in this order
    holes = []
    if args.luminaires in ("panel", "emissive"):
        holes = [(cx - PANEL / 2, cx + PANEL / 2, cz - PANEL / 2, cz + PANEL / 2) for cx, cz in spots]
    if args.luminaires in ("panel", "point"):
        lights += photometric_lights(name, args.luminaires, spots, cols, rows, x0, x1, z0, z1, y1 - RECESS,
                                     LAMP_FLUX_LM * factors[0])
    for (a0, a1, b0, b1) in rect_with_holes((x0, x1, z0, z1), holes):
        w.polygon(name + "_ceiling", "ceiling", [[a0, y1, b0], [a1, y1, b0], [a1, y1, b1], [a0, y1, b1]], [0, -1, 0])
    panel_area = 0.0
    for j, (a0, a1, b0, b1) in enumerate(holes):
        group = "%s_panel%d" % (name, j)
        if args.luminaires == "emissive":  # each panel its own material, so that its flux is its own
            w.material(group, (0.75, 0.75, 0.75))
            w.panel_flux[group] = FLUX_PER_LUMINAIRE_LM * factors[j]
        w.polygon(group, group if args.luminaires == "emissive" else "panel",
                  [[a0, y1, b0], [a1, y1, b0], [a1, y1, b1], [a0, y1, b1]], [0, -1, 0])
        panel_area += (a1 - a0) * (b1 - b0)
    w.polygon(name + "_wall", "wall", [[x0, y0, z0], [x0, y0, z1], [x0, y1, z1], [x0, y1, z0]], [1, 0, 0])
    w.polygon(name + "_wall", "wall", [[x1, y0, z0], [x1, y0, z1], [x1, y1, z1], [x1, y1, z0]], [-1, 0, 0])
    wx0 = (x0 + x1) / 2 - WINDOW_W / 2
    window = (wx0, wx0 + WINDOW_W, y0 + WINDOW_SILL, y0 + WINDOW_HEAD)
    dx0 = x0 + 0.3 + rng.uniform(0, 0.4)
    door = (dx0, dx0 + DOOR_W, y0, y0 + DOOR_H)
    facade_z, corridor_z = (z0, z1) if side < 0 else (z1, z0)
    inward = 1 if side < 0 else -1
    if facade:
        wall_face(w, name + "_facade", "wall", "z", facade_z, (x0, x1), (y0, y1), [window], [0, 0, inward])
    else:
        wall_face(w, name + "_wall", "wall", "z", facade_z, (x0, x1), (y0, y1), [], [0, 0, inward])
    wall_face(w, name + "_wall", "wall", "z", corridor_z, (x0, x1), (y0, y1), [door], [0, 0, -inward])
    if facade:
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
    if args.luminaires == "panel":
        w.material("panel", (0.75, 0.75, 0.75))  # the photometric panels' opal diffusers
    n, bands, stairs = args.offices, args.corridors, args.floors > 1
    if stairs:
        w.material("stair", (0.45, 0.44, 0.42))  # grey concrete
    length = n * OFFICE_W
    # Across a corridor (z): south offices, wall, corridor, wall, north offices: a band.
    # Bands follow one another along z, a wall apart.
    z_s1 = OFFICE_D
    z_c0, z_c1 = z_s1 + WALL_T, z_s1 + WALL_T + CORRIDOR_D
    z_n0, z_n1 = z_c1 + WALL_T, z_c1 + WALL_T + OFFICE_D
    band_pitch = z_n1 + WALL_T
    # East of the offices: with several corridors, a cross corridor joining their ends
    # (x in [xc0, xc1], z from the first corridor to the last); then the stairwell.
    xc0 = length + WALL_T
    xc1 = xc0 + CORRIDOR_D
    zx0, zx1 = z_c0, (bands - 1) * band_pitch + z_c1
    sx0 = (xc1 if bands > 1 else length) + WALL_T
    zc = (zx0 + zx1) / 2
    stair_door = (zc - STAIR_DOOR_W / 2, zc + STAIR_DOOR_W / 2)
    grids, views, lights = [], [], []
    for f in range(args.floors):
        y0 = f * (STOREY_H + SLAB_T)
        y1 = y0 + STOREY_H
        tag = "f%d" % f
        stair_hole = [(stair_door[0], stair_door[1], y0, y0 + DOOR_H)] if stairs else []
        for k in range(bands):
            dz = k * band_pitch
            band = "" if k == 0 else "c%d" % k
            doors = {-1: [], 1: []}
            for i in range(n):
                x0 = i * OFFICE_W + (WALL_T / 2 if i > 0 else 0.0)
                x1 = (i + 1) * OFFICE_W - (WALL_T / 2 if i < n - 1 else 0.0)
                for side, (z0, z1) in ((-1, (dz, dz + z_s1)), (1, (dz + z_n0, dz + z_n1))):
                    facade = k == 0 if side < 0 else k == bands - 1
                    door, _ = office(w, rng, args, "%s_%s%s%02d" % (tag, band, "s" if side < 0 else "n", i),
                                     x0, x1, y0, z0, z1, side, lights, grids, facade)
                    doors[side].append(door)
            c = tag + "_corridor" + ("" if k == 0 else str(k))
            zk0, zk1 = dz + z_c0, dz + z_c1
            xe = xc0 if bands > 1 else length  # the corridor's east end (its passage, with a cross corridor)
            w.polygon(c + "_floor", "floor", [[0, y0, zk0], [xe, y0, zk0], [xe, y0, zk1], [0, y0, zk1]], [0, 1, 0])
            w.polygon(c + "_ceiling", "ceiling", [[0, y1, zk0], [xe, y1, zk0], [xe, y1, zk1], [0, y1, zk1]],
                      [0, -1, 0])
            w.polygon(c + "_wall", "wall", [[0.0, y0, zk0], [0.0, y0, zk1], [0.0, y1, zk1], [0.0, y1, zk0]], [1, 0, 0])
            if bands == 1 and not stairs:
                w.polygon(c + "_wall", "wall", [[xe, y0, zk0], [xe, y0, zk1], [xe, y1, zk1], [xe, y1, zk0]],
                          [-1, 0, 0])
            elif bands == 1:  # the doorway to the stairwell
                wall_face(w, c + "_wall", "wall", "x", xe, (zk0, zk1), (y0, y1), stair_hole, [-1, 0, 0])
            for side, plane, facing, thickness in ((-1, zk0, [0, 0, 1], (dz + z_s1, zk0)),
                                                   (1, zk1, [0, 0, -1], (zk1, dz + z_n0))):
                wall_face(w, c + "_wall", "wall", "z", plane, (0.0, xe), (y0, y1), doors[side], facing)
                for d in doors[side]:
                    reveal(w, c + "_door_reveal", "reveal", thickness[0], thickness[1], *d)
            views.append({"name": c, "eye_m": [0.6, y0 + 1.6, (zk0 + zk1) / 2],
                          "look_at_m": [length, y0 + 1.4, (zk0 + zk1) / 2], "up": [0, 1, 0], "vfov_deg": 60,
                          "size": [768, 432], "spp": 4})
            if k == 0:
                views.append({"name": tag + "_office", "eye_m": [0.4, y0 + 1.6, z_s1 - 0.4],
                              "look_at_m": [OFFICE_W - 0.5, y0 + 1.0, 0.8], "up": [0, 1, 0], "vfov_deg": 65,
                              "size": [768, 512], "spp": 4})
        if bands > 1:
            c = tag + "_crosscorridor"
            w.polygon(c + "_floor", "floor", [[xc0, y0, zx0], [xc1, y0, zx0], [xc1, y0, zx1], [xc0, y0, zx1]],
                      [0, 1, 0])
            w.polygon(c + "_ceiling", "ceiling", [[xc0, y1, zx0], [xc1, y1, zx0], [xc1, y1, zx1], [xc0, y1, zx1]],
                      [0, -1, 0])
            ends = [(k * band_pitch + z_c0, k * band_pitch + z_c1, y0, y1) for k in range(bands)]
            wall_face(w, c + "_wall", "wall", "x", xc0, (zx0, zx1), (y0, y1), ends, [1, 0, 0])
            wall_face(w, c + "_wall", "wall", "x", xc1, (zx0, zx1), (y0, y1), stair_hole, [-1, 0, 0])
            w.polygon(c + "_wall", "wall", [[xc0, y0, zx0], [xc1, y0, zx0], [xc1, y1, zx0], [xc0, y1, zx0]], [0, 0, 1])
            w.polygon(c + "_wall", "wall", [[xc0, y0, zx1], [xc1, y0, zx1], [xc1, y1, zx1], [xc0, y1, zx1]],
                      [0, 0, -1])
            views.append({"name": c, "eye_m": [round((xc0 + xc1) / 2, 4), y0 + 1.6, round(zx0 + 0.4, 4)],
                          "look_at_m": [round((xc0 + xc1) / 2, 4), y0 + 1.4, round(zx1, 4)], "up": [0, 1, 0],
                          "vfov_deg": 60, "size": [768, 432], "spp": 4})
    if stairs:
        stairwell(w, args.floors, sx0, zc, views)
    return w, grids, views, lights


def to_z_up(w, grids, views, lights):
    """Turns the building from y up to z up, +90 deg about x: (x, y, z) -> (x, -z, y), a proper
    rotation, so faces keep their fronts. Points and directions alike."""
    def turn(v):
        return [v[0], -v[2] + 0.0, v[1]]
    w.groups = [(g, m, [[turn(p) for p in poly] for poly in polys]) for g, m, polys in w.groups]
    for entry in lights + grids + views:
        for key in ("position_m", "axis", "c0", "origin_m", "u_m", "v_m", "normal", "eye_m", "look_at_m", "up"):
            if key in entry:
                entry[key] = turn(entry[key])
        if "points" in entry:
            entry["points"] = [turn(p) for p in entry["points"]]


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("out_dir")
    ap.add_argument("--floors", type=int, default=1)
    ap.add_argument("--offices", type=int, default=1, help="offices per side of each corridor, per floor")
    ap.add_argument("--corridors", type=int, default=1, help="double-loaded corridors side by side, per floor")
    ap.add_argument("--max-edge", type=float, default=0.25, help="meshing: maximum patch edge (m)")
    ap.add_argument("--luminaires", choices=("panel", "point", "emissive"), default="panel",
                    help="photometric recessed panels, photometric downlights, or emissive panels")
    ap.add_argument("--per-office", type=int, default=2, help="luminaires per office")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--wall-reflectance", type=float, default=0.6)
    ap.add_argument("--floor-reflectance", type=float, default=0.25)
    ap.add_argument("--ceiling-reflectance", type=float, default=0.8)
    ap.add_argument("--name", default=None)
    ap.add_argument("--up", choices=("y", "z"), default="y",
                    help="the scene's up axis: y (default), or z as Rhino, Revit and Honeybee write "
                         "(every point and direction turned by +90 deg about x: (x, y, z) -> (x, -z, y))")
    args = ap.parse_args()
    for r in (args.wall_reflectance, args.floor_reflectance, args.ceiling_reflectance):
        if not 0 <= r < 1:
            ap.error("reflectances must lie in [0, 1)")
    if args.floors < 1 or args.offices < 1 or args.corridors < 1 or args.per_office < 1 or args.max_edge <= 0:
        ap.error("floors, offices, corridors and per-office must be at least 1, and max-edge positive")
    w, grids, views, lights = build(args)
    if args.up == "z":
        to_z_up(w, grids, views, lights)
    os.makedirs(args.out_dir, exist_ok=True)
    if args.luminaires == "panel":
        luminaires.write_panel_ldt(os.path.join(args.out_dir, PHOTOMETRY["panel"]), "data/buildings/make_building.py")
    elif args.luminaires == "point":
        luminaires.write_downlight_ies(os.path.join(args.out_dir, PHOTOMETRY["point"]),
                                       "data/buildings/make_building.py")
    corridors = "" if args.corridors == 1 else "-%dc" % args.corridors
    name = args.name or "building-%df-%do%s-%s" % (args.floors, args.offices, corridors, args.luminaires)
    layout = "a corridor" if args.corridors == 1 else "each of %d corridors (%d rows of offices)" % (
        args.corridors, 2 * args.corridors)
    stairs = "" if args.floors == 1 else "\nA stairwell at the east end joins the floors."
    w.write(os.path.join(args.out_dir, "building.obj"), "building.mtl",
            "A generated building: %d floor(s) of 2 x %d offices along %s.%s\n"
            "Made by data/buildings/make_building.py (seed %d). Units: metres."
            % (args.floors, args.offices, layout, stairs, args.seed))
    materials = {m: {"emission_flux_lm": round(f, 1), "emission_color": list(PANEL_COLOR)}
                 for m, f in sorted(w.panel_flux.items())}
    scene = {"name": name,
             "up": args.up,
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
