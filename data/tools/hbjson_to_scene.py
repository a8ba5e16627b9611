#!/usr/bin/env python3
"""Converts a Honeybee model (HBJSON, Ladybug Tools' honeybee-schema) to a lightwell scene.

    python3 data/tools/hbjson_to_scene.py MODEL.hbjson OUT_DIR [--max-edge M]
        [--light-flux-lm F] [--grid-spacing S] [--grid-height H] [--name NAME] [--inset-m D]

writes OUT_DIR/model.obj, model.mtl and scene.json:

- Coordinates: Honeybee is z-up in the model's units; lightwell is y-up in metres. A point
  (x, y, z) becomes (x, z, -y) metres, a proper rotation, so faces keep their orientation.
- Room faces: Honeybee's point out of their room; each is written facing into it, one OBJ
  group (lightwell surface) per face, named after its identifier. AirBoundary faces are left
  out (open). Walls between rooms come once per room, back to back, as in the model.
- Apertures (windows) and the holes of a face are cut out of their parent and left open:
  light leaves through them. Doors are cut out too and written as their own opaque faces
  (one group each), facing into the room. A glass door (is_glass) is an opening, like a
  window. Faces with openings are split into trapezoids that share their corners (no
  T-junctions), so that lightwell merges them back into one planar region.
- Shades (orphaned, room, face, aperture and door shades, and shade meshes) are two-sided:
  two faces back to back in one group.
- Faces back to back (walls between rooms, the sides of a shade) coincide, as in the model.
  The solve is right with them (its visibility rays stop short of a face's plane), but a
  rendered view z-fights between the two faces. --inset-m D (e.g. 0.001) moves every room
  face D into its room, and each side of a two-sided face D/2 out, to keep them apart.
- Materials: the face's own Radiance modifier if it has one, else its room's modifier set,
  else the model's global modifier set, else honeybee-radiance's defaults (see GENERIC).
- Lights: one isotropic point light per room at its floor's centroid in plan (moved inside
  the floor if the centroid lies outside a concave one), --light-flux-lm (1000 lm) each,
  0.3 m below the room's highest point.
- Grids: one work-plane grid per room, an explicit point list on a square lattice of
  --grid-spacing (0.5 m), aligned with the floor's longest edge, --grid-height (0.8 m)
  above the floor, inside the floor and at least 0.25 m from its edges, facing up. The
  model's own Radiance sensor grids, if any, are added as grids named sensor_<id>.
- Views: an interior view at eye height (1.6 m) in the largest room, and the model's own
  perspective Radiance views, if any.

Faces of less than 1e-9 m² are skipped with a warning on stderr. Only the Python standard
library is used.
"""
import argparse
import json
import math
import os
import re
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from objwriter import ObjWriter  # noqa: E402

UNITS_M = {"Meters": 1.0, "Millimeters": 0.001, "Centimeters": 0.01, "Feet": 0.3048, "Inches": 0.0254}
MIN_AREA_M2 = 1e-9
SNAP_M = 1e-7          # coordinates of one face closer than this are snapped together
EDGE_CLEARANCE_M = 0.25
EYE_HEIGHT_M, LIGHT_DROP_M = 1.6, 0.3

# honeybee-radiance's default modifiers (honeybee_radiance/lib/modifiers.py, loaded from its
# modifier library) and the default ModifierSet that uses them (Generic_Interior_Visible_
# Modifier_Set, honeybee_radiance/modifierset.py): plastic, grey, specularity 0, roughness 0.
# Interior and exterior modifiers of walls, floors and roofs/ceilings are the same in it.
# Orphaned shades get generic_context (honeybee_radiance/properties/shade.py); shades with a
# parent get the set's interior or exterior shade modifier. Windows are glass (vis 0.64
# exterior, 0.88 interior), but lightwell leaves them open.
GENERIC = {
    "generic_floor_0.20": 0.20,
    "generic_wall_0.50": 0.50,
    "generic_ceiling_0.80": 0.80,
    "generic_opaque_door_0.50": 0.50,
    "generic_interior_shade_0.50": 0.50,
    "generic_exterior_shade_0.35": 0.35,
    "generic_context_0.20": 0.20,
}
GENERIC_SET = {
    "wall_set": {"interior_modifier": "generic_wall_0.50", "exterior_modifier": "generic_wall_0.50"},
    "floor_set": {"interior_modifier": "generic_floor_0.20", "exterior_modifier": "generic_floor_0.20"},
    "roof_ceiling_set": {"interior_modifier": "generic_ceiling_0.80", "exterior_modifier": "generic_ceiling_0.80"},
    "door_set": {"interior_modifier": "generic_opaque_door_0.50", "exterior_modifier": "generic_opaque_door_0.50",
                 "overhead_modifier": "generic_opaque_door_0.50"},
    "shade_set": {"interior_modifier": "generic_interior_shade_0.50",
                  "exterior_modifier": "generic_exterior_shade_0.35"},
}
FACE_SETS = {"Wall": "wall_set", "Floor": "floor_set", "RoofCeiling": "roof_ceiling_set"}


def warn(msg):
    print("hbjson_to_scene: warning: " + msg, file=sys.stderr)


def sanitize(name):
    return re.sub(r"[^A-Za-z0-9_-]", "_", name) or "unnamed"


def unique(name, taken):
    out, k = name, 2
    while out in taken:
        out, k = "%s_%d" % (name, k), k + 1
    taken.add(out)
    return out


# ---- vectors -------------------------------------------------------------------------------

def sub(a, b):
    return [a[i] - b[i] for i in range(3)]


def add(a, b):
    return [a[i] + b[i] for i in range(3)]


def scale(a, s):
    return [c * s for c in a]


def dot(a, b):
    return sum(a[i] * b[i] for i in range(3))


def cross(a, b):
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def norm(a):
    return math.sqrt(dot(a, a))


def unit(a):
    n = norm(a)
    return [c / n for c in a]


def newell(poly):
    """Twice the vector area of a 3D polygon (its normal by the right-hand rule)."""
    n = [0.0, 0.0, 0.0]
    for i, p in enumerate(poly):
        q = poly[(i + 1) % len(poly)]
        n[0] += (p[1] - q[1]) * (p[2] + q[2])
        n[1] += (p[2] - q[2]) * (p[0] + q[0])
        n[2] += (p[0] - q[0]) * (p[1] + q[1])
    return n


def area2d(poly):
    return 0.5 * sum(p[0] * q[1] - q[0] * p[1] for p, q in zip(poly, poly[1:] + poly[:1]))


def inside2d(pt, poly):
    x, y = pt
    c = False
    for (x0, y0), (x1, y1) in zip(poly, poly[1:] + poly[:1]):
        if (y0 > y) != (y1 > y) and x < x0 + (y - y0) * (x1 - x0) / (y1 - y0):
            c = not c
    return c


def seg_dist2d(p, a, b):
    dx, dy = b[0] - a[0], b[1] - a[1]
    L = dx * dx + dy * dy
    t = 0.0 if L == 0 else max(0.0, min(1.0, ((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / L))
    return math.hypot(p[0] - a[0] - t * dx, p[1] - a[1] - t * dy)


# ---- cutting openings out of a planar face --------------------------------------------------

def plane_basis(n):
    """Unit in-plane axes (a, b) for a face of normal n: a horizontal unless the face is."""
    n = unit(n)
    a = cross([0.0, 1.0, 0.0], n)
    if norm(a) < 1e-6:
        a = cross(n, [0.0, 0.0, 1.0])  # a horizontal face: a along x
    a = unit(a)
    return a, cross(n, a)


def _cluster(values, tol):
    """Maps each value to the first of its run of values less than tol apart."""
    rep, out = None, {}
    for v in sorted(set(values)):
        if rep is None or v - rep > tol:
            rep = v
        out[v] = rep
    return out


def _v_at(e, u):
    u0, v0, u1, v1 = e
    if u == u0:
        return v0
    if u == u1:
        return v1
    return v0 + (u - u0) * (v1 - v0) / (u1 - u0)


def subtract_2d(outer, holes):
    """outer minus the union of holes (2D polygons, any orientation, concave, holes touching
    or crossing the outline or one another): a list of polygons (trapezoids between the
    u-coordinates of every vertex and crossing, with the corners of their neighbours added
    along their vertical sides, so that the pieces meet corner to corner)."""
    rings = [outer] + holes
    snap = _cluster([p[0] for r in rings for p in r], SNAP_M)
    rings = [[(snap[p[0]], p[1]) for p in r] for r in rings]
    edges = []  # (ring, (u0, v0, u1, v1)) with u0 < u1; vertical edges bound no slab
    for k, r in enumerate(rings):
        for p, q in zip(r, r[1:] + r[:1]):
            if p[0] != q[0]:
                edges.append((k, (p[0], p[1], q[0], q[1]) if p[0] < q[0] else (q[0], q[1], p[0], p[1])))
    us = set(snap.values())
    for i in range(len(edges)):  # crossings of edges inside their spans are slab bounds too
        a = edges[i][1]
        for j in range(i + 1, len(edges)):
            b = edges[j][1]
            lo, hi = max(a[0], b[0]), min(a[2], b[2])
            if hi - lo <= SNAP_M:
                continue
            d0, d1 = _v_at(a, lo) - _v_at(b, lo), _v_at(a, hi) - _v_at(b, hi)
            if d0 * d1 < 0:
                u = lo + (hi - lo) * d0 / (d0 - d1)
                if u - lo > SNAP_M and hi - u > SNAP_M:
                    us.add(u)
    us = sorted(us)
    us = [u for i, u in enumerate(us) if i == 0 or u - us[i - 1] > SNAP_M]
    traps = []  # (u_left, u_right, bottom edge, top edge)
    for ul, ur in zip(us, us[1:]):
        um = 0.5 * (ul + ur)
        cross_ = sorted(((_v_at(e, um), k, e) for k, e in edges if e[0] <= ul and e[2] >= ur),
                        key=lambda c: c[0])
        parity = [False] * len(rings)
        run = None
        for i in range(len(cross_) - 1):
            parity[cross_[i][1]] = not parity[cross_[i][1]]
            if cross_[i + 1][0] - cross_[i][0] <= SNAP_M:
                continue  # an empty interval neither starts nor ends a run
            if parity[0] and not any(parity[1:]):
                run = [cross_[i][2] if run is None else run[0], cross_[i + 1][2]]
            elif run is not None:
                traps.append((ul, ur, run[0], run[1]))
                run = None
        if run is not None:
            traps.append((ul, ur, run[0], run[1]))
    # Every corner on each vertical line, so that neighbours share them.
    side = {}
    for ul, ur, eb, et in traps:
        for u in (ul, ur):
            side.setdefault(u, []).extend([_v_at(eb, u), _v_at(et, u)])
    canon = {u: _cluster(vs, 1e-9) for u, vs in side.items()}
    points = {u: sorted(set(c.values())) for u, c in canon.items()}
    polys = []
    for ul, ur, eb, et in traps:
        bl, tl = canon[ul][_v_at(eb, ul)], canon[ul][_v_at(et, ul)]
        br, tr = canon[ur][_v_at(eb, ur)], canon[ur][_v_at(et, ur)]
        poly = [(ul, bl), (ur, br)] + [(ur, v) for v in points[ur] if br < v < tr] + [(ur, tr), (ul, tl)] + \
            [(ul, v) for v in reversed(points[ul]) if bl < v < tl]
        poly = [p for i, p in enumerate(poly) if p != poly[i - 1]]
        if len(poly) >= 3 and abs(area2d(poly)) > MIN_AREA_M2:
            polys.append(poly)
    return polys


def cut(outer, holes):
    """A 3D face `outer` minus the `holes` in its plane: a list of 3D polygons (the face
    itself when no hole touches it)."""
    n = newell(outer)
    if not holes:
        return [outer]
    a, b = plane_basis(n)
    o = outer[0]
    flat = lambda poly: [(dot(sub(p, o), a), dot(sub(p, o), b)) for p in poly]  # noqa: E731
    out2 = flat(outer)
    holes2 = [h for h in (flat(h) for h in holes) if abs(area2d(h)) > MIN_AREA_M2]
    if not holes2:
        return [outer]
    return [[add(o, add(scale(a, u), scale(b, v))) for u, v in poly] for poly in subtract_2d(out2, holes2)]


# ---- materials ------------------------------------------------------------------------------

class Materials:
    def __init__(self, model):
        rad = model.get("properties", {}).get("radiance", {}) or {}
        self.modifiers = {}
        gset = rad.get("global_modifier_set") or {}
        for m in (gset.get("modifiers") or []) + (rad.get("modifiers") or []):
            self.modifiers[m["identifier"]] = m
        self.sets = {s["identifier"]: s for s in rad.get("modifier_sets") or []}
        self.global_set = gset
        self.used = {}  # material name -> reflectance
        self.warned = set()

    def _from_sets(self, room, subset, key):
        chain = []
        if room is not None:
            sid = ((room.get("properties") or {}).get("radiance") or {}).get("modifier_set")
            if sid in self.sets:
                chain.append(self.sets[sid])
        chain += [self.global_set, GENERIC_SET]
        for s in chain:
            mid = (s.get(subset) or {}).get(key)
            if mid:
                return mid
        return None

    def _reflectance(self, mid):
        if mid in self.modifiers:
            m = self.modifiers[mid]
            t = m.get("type")
            if t in ("Plastic", "Metal", "Trans"):
                rgb = [m.get(c + "_reflectance", 0.0) * (1 - m.get("specularity", 0.0)) for c in "rgb"]
                if t == "Trans":
                    rgb = [c * (1 - m.get("transmitted_diff", 0.0)) for c in rgb]
                return rgb
            if mid not in self.warned:
                warn("modifier %s is %s, not plastic/metal/trans: its face gets its type's default" % (mid, t))
                self.warned.add(mid)
            return None
        if mid in GENERIC:
            return [GENERIC[mid]] * 3
        return None

    def get(self, obj, room, subset, key, fallback):
        """The material of `obj` (a face, door or shade): its own modifier, else `key` of
        `subset` in the room's, the model's or the generic modifier set."""
        own = ((obj.get("properties") or {}).get("radiance") or {}).get("modifier")
        rgb, mid = None, None
        if own:
            rgb, mid = self._reflectance(own), own
            if rgb is None and own not in self.modifiers and own not in self.warned:
                warn("modifier %s of %s is not in the model" % (own, obj["identifier"]))
                self.warned.add(own)
        if rgb is None:
            mid = (self._from_sets(room, subset, key) if subset else None) or fallback
            rgb = self._reflectance(mid)
            if rgb is None:
                mid, rgb = fallback, [GENERIC[fallback]] * 3
        if max(rgb) >= 1:
            warn("modifier %s reflects %s; clamped below 1" % (mid, rgb))
            rgb = [min(c, 0.99) for c in rgb]
        name = sanitize(mid)
        self.used[name] = rgb
        return name


# ---- the model ------------------------------------------------------------------------------

class Converter:
    def __init__(self, model, args):
        self.model, self.args = model, args
        self.s = UNITS_M.get(model.get("units", "Meters"))
        if self.s is None:
            sys.exit("hbjson_to_scene: error: unknown units %r" % model.get("units"))
        self.w = ObjWriter()
        self.mats = Materials(model)
        self.groups, self.names = set(), set()
        self.lights, self.grids, self.views = [], [], []
        self.stats = {"faces": 0, "openings": 0, "doors": 0, "shades": 0, "air": 0, "skipped": 0}

    def lw(self, p):
        return [p[0] * self.s, p[2] * self.s, -p[1] * self.s]

    def poly(self, geo):
        return [self.lw(p) for p in geo["boundary"]], [[self.lw(p) for p in h] for h in geo.get("holes") or []]

    def put(self, group, material, poly, facing, sides):
        """Writes `poly` facing `facing` (sides 1), or both ways (sides 2), moved by the inset
        (split between the sides) along the way it faces."""
        for fc in ([facing] if sides == 1 else [facing, scale(facing, -1)]):
            shift = scale(unit(fc), self.args.inset_m / sides)
            self.w.polygon(group, material, [add(q, shift) for q in poly], fc)

    def degenerate(self, obj, poly, what):
        if len(poly) < 3 or norm(newell(poly)) / 2 < MIN_AREA_M2:
            warn("skipped degenerate %s %s (area < 1e-9 m²)" % (what, obj.get("identifier")))
            self.stats["skipped"] += 1
            return True
        return False

    def shade(self, sh, room, indoor):
        outer, holes = self.poly(sh["geometry"])
        if self.degenerate(sh, outer, "shade"):
            return
        if room is None:  # orphaned: its own modifier, else generic_context
            mat = self.mats.get(sh, None, None, None, "generic_context_0.20")
        else:
            mat = self.mats.get(sh, room, "shade_set", "interior_modifier" if indoor else "exterior_modifier",
                                "generic_interior_shade_0.50" if indoor else "generic_exterior_shade_0.35")
        n = newell(outer)
        group = unique(sanitize(sh["identifier"]), self.groups)
        for p in cut(outer, holes):
            self.put(group, mat, p, n, 2)
        self.stats["shades"] += 1

    def shades_of(self, obj, room):
        for sh in obj.get("indoor_shades") or []:
            self.shade(sh, room, True)
        for sh in obj.get("outdoor_shades") or []:
            self.shade(sh, room, False)

    def face(self, f, room, inward):
        """A face of a room (inward = True) or an orphaned face (two-sided)."""
        ftype = f.get("face_type", "Wall")
        if ftype == "AirBoundary":
            self.stats["air"] += 1
            return
        outer, holes = self.poly(f["geometry"])
        if self.degenerate(f, outer, "face"):
            return
        n = newell(outer)  # out of the room
        bc = (f.get("boundary_condition") or {}).get("type", "Outdoors")
        subset = FACE_SETS.get(ftype, "wall_set")
        fallback = {"wall_set": "generic_wall_0.50", "floor_set": "generic_floor_0.20",
                    "roof_ceiling_set": "generic_ceiling_0.80"}[subset]
        mat = self.mats.get(f, room, subset, "exterior_modifier" if bc == "Outdoors" else "interior_modifier",
                            fallback)
        for ap in f.get("apertures") or []:
            h, _ = self.poly(ap["geometry"])
            holes.append(h)
            self.stats["openings"] += 1
            self.shades_of(ap, room)
        doors = []
        for d in f.get("doors") or []:
            h, _ = self.poly(d["geometry"])
            if self.degenerate(d, h, "door"):
                continue
            holes.append(h)
            if d.get("is_glass"):
                self.stats["openings"] += 1
            else:
                doors.append((d, h))
            self.shades_of(d, room)
        sides = 1 if inward else 2
        group = unique(sanitize(f["identifier"]), self.groups)
        for p in cut(outer, holes):
            if norm(newell(p)) / 2 >= MIN_AREA_M2:
                self.put(group, mat, p, scale(n, -1), sides)
        self.stats["faces"] += 1
        for d, h in doors:
            dbc = (d.get("boundary_condition") or {}).get("type", bc)
            key = "interior_modifier" if dbc == "Surface" else \
                "exterior_modifier" if ftype == "Wall" else "overhead_modifier"
            dmat = self.mats.get(d, room, "door_set", key, "generic_opaque_door_0.50")
            dg = unique(sanitize(d["identifier"]), self.groups)
            self.put(dg, dmat, h, scale(n, -1), sides)
            self.stats["doors"] += 1
        self.shades_of(f, room)

    # -- per-room light, grid and view (in Honeybee plan coordinates, x and y, metres) --

    def floor_plan(self, room):
        """The room's floor faces: [(outer 2D, holes 2D, 3D plane point, normal)], and the
        edges that bound the floor (those not shared by two floor faces)."""
        floors = []
        for f in room["faces"]:
            if f.get("face_type") != "Floor":
                continue
            g = f["geometry"]
            pts = [scale(p, self.s) for p in g["boundary"]]
            n = newell(pts)
            if abs(n[2]) < 1e-9 * max(1.0, norm(n)) or norm(n) < 2 * MIN_AREA_M2:
                continue
            holes = [[(p[0] * self.s, p[1] * self.s) for p in h] for h in g.get("holes") or []]
            floors.append(([(p[0], p[1]) for p in pts], holes, pts[0], n))
        count = {}
        for outer, holes, _, _ in floors:
            for ring in [outer] + holes:
                for p, q in zip(ring, ring[1:] + ring[:1]):
                    key = tuple(sorted([(round(p[0], 6), round(p[1], 6)), (round(q[0], 6), round(q[1], 6))]))
                    count[key] = count.get(key, 0) + 1
        edges = [k for k, c in count.items() if c == 1 and k[0] != k[1]]
        return floors, edges

    @staticmethod
    def on_floor(pt, floors):
        for outer, holes, o, n in floors:
            if inside2d(pt, outer) and not any(inside2d(pt, h) for h in holes):
                return o[2] - (n[0] * (pt[0] - o[0]) + n[1] * (pt[1] - o[1])) / n[2]
        return None

    @staticmethod
    def lattice(floors, spacing, direction):
        """Points of a square lattice over the floors' extent, axes along `direction`."""
        c, s = direction
        pts = [p for outer, _, _, _ in floors for p in outer]
        us = [p[0] * c + p[1] * s for p in pts]
        vs = [-p[0] * s + p[1] * c for p in pts]
        nu, nv = int((max(us) - min(us)) / spacing), int((max(vs) - min(vs)) / spacing)
        u0 = min(us) + (max(us) - min(us) - nu * spacing) / 2
        v0 = min(vs) + (max(vs) - min(vs) - nv * spacing) / 2
        for j in range(nv + 1):
            for i in range(nu + 1):
                u, v = u0 + i * spacing, v0 + j * spacing
                yield (u * c - v * s, u * s + v * c)

    def room_extras(self, room, flux):
        name = unique(sanitize(room.get("display_name") or room["identifier"]), self.names)
        floors, edges = self.floor_plan(room)
        top = max(p[2] for f in room["faces"] for p in f["geometry"]["boundary"]) * self.s
        if not floors or not edges:
            warn("room %s has no floor face: no light, no grid" % room["identifier"])
            return None
        a_tot, cx, cy = 0.0, 0.0, 0.0
        for outer, holes, _, _ in floors:
            for ring, sign in [(outer, 1)] + [(h, -1) for h in holes]:
                a, c = abs(area2d(ring)) * sign, centroid2d(ring)
                a_tot, cx, cy = a_tot + a, cx + a * c[0], cy + a * c[1]
        centre = (cx / a_tot, cy / a_tot)
        clearance = lambda p: min(seg_dist2d(p, a, b) for a, b in edges)  # noqa: E731
        longest = max(edges, key=lambda e: math.hypot(e[1][0] - e[0][0], e[1][1] - e[0][1]))
        L = math.hypot(longest[1][0] - longest[0][0], longest[1][1] - longest[0][1])
        direction = ((longest[1][0] - longest[0][0]) / L, (longest[1][1] - longest[0][1]) / L)
        if self.on_floor(centre, floors) is None or clearance(centre) < LIGHT_DROP_M:
            cands = [p for p in self.lattice(floors, 0.1, direction) if self.on_floor(p, floors) is not None]
            if cands:
                good = [p for p in cands if clearance(p) >= LIGHT_DROP_M] or cands
                moved = min(good, key=lambda p: math.hypot(p[0] - centre[0], p[1] - centre[1]))
                warn("room %s: its floor's centroid lies outside the floor; light and view moved %.2f m inside"
                     % (room["identifier"], math.hypot(moved[0] - centre[0], moved[1] - centre[1])))
                centre = moved
        self.lights.append({"name": name, "position_m": rnd([centre[0], top - LIGHT_DROP_M, -centre[1]]),
                            "flux_lm": flux, "distribution": "isotropic"})
        points = []
        for p in self.lattice(floors, self.args.grid_spacing, direction):
            z = self.on_floor(p, floors)
            if z is not None and clearance(p) >= EDGE_CLEARANCE_M - 1e-9:
                points.append(rnd([p[0], z + self.args.grid_height, -p[1]]))
        if points:
            self.grids.append({"name": name, "points": points, "normal": [0, 1, 0]})
        else:
            warn("room %s: no grid point lies %.2f m inside its floor: no grid" % (room["identifier"],
                                                                                   EDGE_CLEARANCE_M))
        return name, a_tot, floors, centre, clearance, direction

    def interior_view(self, extras):
        name, _, floors, centre, clearance, direction = extras
        z0 = self.on_floor(centre, floors) or 0.0
        cands = [p for p in self.lattice(floors, 0.25, direction)
                 if self.on_floor(p, floors) is not None and clearance(p) >= 0.4]

        def visible(p):
            return all(self.on_floor((p[0] + t / 20 * (centre[0] - p[0]), p[1] + t / 20 * (centre[1] - p[1])),
                                     floors) is not None for t in range(21))
        cands = [p for p in cands if visible(p)]
        if not cands:
            return
        eye = max(cands, key=lambda p: math.hypot(p[0] - centre[0], p[1] - centre[1]))
        if math.hypot(eye[0] - centre[0], eye[1] - centre[1]) < 0.5:
            return
        self.views.append({"name": name + "_interior", "eye_m": rnd([eye[0], z0 + EYE_HEIGHT_M, -eye[1]]),
                           "look_at_m": rnd([centre[0], z0 + 1.0, -centre[1]]), "up": [0, 1, 0],
                           "vfov_deg": 60, "size": [768, 512], "spp": 4})

    def radiance_extras(self):
        rad = self.model.get("properties", {}).get("radiance", {}) or {}
        for g in rad.get("sensor_grids") or []:
            pts = [{"position_m": rnd(self.lw(s["pos"])), "normal": rnd(unit(self.lw(s["dir"])), 6)}
                   for s in g.get("sensors") or [] if norm(s["dir"]) > 0]
            if pts:
                self.grids.append({"name": unique("sensor_" + sanitize(g["identifier"]), self.names),
                                   "points": pts})
        for v in rad.get("views") or []:
            if v.get("view_type", "v") != "v":
                warn("view %s is not a perspective view: left out" % v["identifier"])
                continue
            eye, d, up = self.lw(v["position"]), [v["direction"][0], v["direction"][2], -v["direction"][1]], \
                [v["up_vector"][0], v["up_vector"][2], -v["up_vector"][1]]
            hs, vs = v.get("h_size", 60.0), v.get("v_size", 60.0)
            aspect = math.tan(math.radians(hs) / 2) / math.tan(math.radians(vs) / 2)
            upp = sub(up, scale(unit(d), dot(up, unit(d))))
            self.views.append({"name": unique("view_" + sanitize(v["identifier"]), self.names),
                               "eye_m": rnd(eye), "look_at_m": rnd(add(eye, unit(d))), "up": rnd(unit(upp), 6),
                               "vfov_deg": vs, "size": [max(1, round(512 * aspect)), 512], "spp": 4})

    def run(self):
        m = self.model
        extras = []
        for room in m.get("rooms") or []:
            if signed_volume(room) < 0:
                warn("room %s: its faces point into it (negative volume); converted as given" % room["identifier"])
            for f in room["faces"]:
                self.face(f, room, inward=True)
            self.shades_of(room, room)
            e = self.room_extras(room, self.args.light_flux_lm)
            if e:
                extras.append(e)
        for f in m.get("orphaned_faces") or []:
            self.face(f, None, inward=False)
        for d in m.get("orphaned_doors") or []:
            h, _ = self.poly(d["geometry"])
            if not self.degenerate(d, h, "door"):
                mat = self.mats.get(d, None, "door_set", "exterior_modifier", "generic_opaque_door_0.50")
                g = unique(sanitize(d["identifier"]), self.groups)
                self.put(g, mat, h, newell(h), 2)
        for sh in m.get("orphaned_shades") or []:
            self.shade(sh, None, False)
        for sm in m.get("shade_meshes") or []:
            mat = self.mats.get(sm, None, None, None, "generic_context_0.20")
            g = unique(sanitize(sm["identifier"]), self.groups)
            verts = [self.lw(p) for p in sm["geometry"]["vertices"]]
            for face in sm["geometry"]["faces"]:
                p = [verts[i] for i in face]
                if norm(newell(p)) / 2 >= MIN_AREA_M2:
                    self.put(g, mat, p, newell(p), 2)
            self.stats["shades"] += 1
        if extras:
            self.interior_view(max(extras, key=lambda e: e[1]))
        self.radiance_extras()


def centroid2d(ring):
    a, cx, cy = 0.0, 0.0, 0.0
    for p, q in zip(ring, ring[1:] + ring[:1]):
        c = p[0] * q[1] - q[0] * p[1]
        a += c
        cx += (p[0] + q[0]) * c
        cy += (p[1] + q[1]) * c
    return (cx / (3 * a), cy / (3 * a)) if a else (sum(p[0] for p in ring) / len(ring),
                                                     sum(p[1] for p in ring) / len(ring))


def signed_volume(room):
    """The room's volume by the divergence theorem: positive when its faces point out."""
    v = 0.0
    for f in room["faces"]:
        pts = f["geometry"]["boundary"]
        for i in range(1, len(pts) - 1):
            v += dot(pts[0], cross(pts[i], pts[i + 1])) / 6
    return v


def rnd(v, digits=4):
    return [round(c, digits) + 0.0 for c in v]


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("model")
    ap.add_argument("out_dir")
    ap.add_argument("--max-edge", type=float, default=0.5, help="meshing: maximum patch edge (m)")
    ap.add_argument("--light-flux-lm", type=float, default=1000.0, help="flux of each room's point light (lm)")
    ap.add_argument("--grid-spacing", type=float, default=0.5, help="work-plane grid spacing (m)")
    ap.add_argument("--grid-height", type=float, default=0.8, help="work-plane height above the floor (m)")
    ap.add_argument("--name", default=None, help="scene name (default: the model's display name)")
    ap.add_argument("--inset-m", type=float, default=0.0,
                    help="move every face this far along the way it faces (m; default 0: as in the model), so "
                         "that faces back to back do not coincide; half each for two-sided ones")
    args = ap.parse_args()
    if args.max_edge <= 0 or args.grid_spacing <= 0 or args.light_flux_lm < 0 or not 0 <= args.inset_m < 0.05:
        ap.error("max-edge and grid-spacing must be positive, light-flux-lm not negative, inset-m in [0, 0.05)")
    with open(args.model) as fh:
        model = json.load(fh)
    c = Converter(model, args)
    c.run()
    for name, rgb in sorted(c.mats.used.items()):
        c.w.material(name, rgb)
    os.makedirs(args.out_dir, exist_ok=True)
    src = os.path.basename(args.model)
    name = args.name or sanitize(model.get("display_name") or model.get("identifier") or "model")
    c.w.write(os.path.join(args.out_dir, "model.obj"), "model.mtl",
              "Converted from the Honeybee model %s by data/tools/hbjson_to_scene.py.\n"
              "Units: metres, y up (Honeybee x, y, z -> x, z, -y)." % src, digits=10)
    reflect = ", ".join("%s %.2f" % (n, rgb[0]) if len(set(rgb)) == 1 else "%s %s" % (n, rgb)
                        for n, rgb in sorted(c.mats.used.items()))
    scene = {
        "name": name,
        "comment": [
            " ".join(["Converted from the Honeybee model %s by data/tools/hbjson_to_scene.py" % src] +
                     [a for a in sys.argv[2:] if a != args.out_dir]),
            "Every room face faces into its room; AirBoundary faces, apertures and glass doors are open.",
            "Diffuse reflectances: %s. From the faces' own Radiance modifiers where they have one, else the "
            "modifier sets; the defaults are honeybee-radiance's generic modifier set (floor 0.20, wall 0.50, "
            "ceiling 0.80, opaque door 0.50, interior shade 0.50, exterior shade 0.35) and generic_context 0.20 "
            "for orphaned shades (honeybee_radiance/lib/modifiers.py, modifierset.py, properties/shade.py)." % reflect,
            "One isotropic %g lm point light per room, %.1f m below its highest point; one work-plane grid per room "
            "at %.2f m, spacing %.2f m." % (args.light_flux_lm, LIGHT_DROP_M, args.grid_height, args.grid_spacing),
        ],
        "geometry": [{"file": "model.obj"}],
        "lights": c.lights,
        "grids": c.grids,
        "views": c.views,
        "meshing": {"max_edge_m": args.max_edge},
        "solver": {"method": "auto"},
    }
    for k in ("lights", "grids", "views"):
        if not scene[k]:
            del scene[k]
    with open(os.path.join(args.out_dir, "scene.json"), "w") as fh:
        json.dump(scene, fh, indent=1)
        fh.write("\n")
    st = c.stats
    print("converted  %s: %d rooms, %d faces (%d air boundaries left open), %d openings, %d doors, %d shades; "
          "%d skipped" % (src, len(model.get("rooms") or []), st["faces"], st["air"], st["openings"], st["doors"],
                          st["shades"], st["skipped"]))
    print("wrote      %s/{model.obj, model.mtl, scene.json}" % args.out_dir)


if __name__ == "__main__":
    main()
