"""Writes OBJ + MTL files of oriented planar polygons, for lightwell's bundled scenes.

Each polygon goes into a named group with a material. Orientation is explicit: the
caller says which way the polygon must face, and the writer orders its vertices so that
the right-hand normal points that way. Coordinates are written in the unit given.
"""
import os


def sub(a, b):
    return [a[i] - b[i] for i in range(3)]


def cross(a, b):
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def dot(a, b):
    return sum(a[i] * b[i] for i in range(3))


def newell_normal(poly):
    n = [0.0, 0.0, 0.0]
    for i, p in enumerate(poly):
        q = poly[(i + 1) % len(poly)]
        n = [n[k] + c for k, c in enumerate(cross(p, q))]
    return n


class ObjWriter:
    def __init__(self):
        self.vertices = []
        self.groups = []  # (group, material, [polygon vertex lists])
        self.materials = {}

    def material(self, name, kd, ke=None, ks=None, ns=None, ni=None, d=None):
        self.materials[name] = dict(Kd=kd, Ke=ke, Ks=ks, Ns=ns, Ni=ni, d=d)

    def polygon(self, group, material, poly, facing):
        """Adds `poly`, ordered so that its normal has a positive dot with `facing`."""
        if dot(newell_normal(poly), facing) < 0:
            poly = list(reversed(poly))
        if not self.groups or self.groups[-1][0] != group or self.groups[-1][1] != material:
            self.groups.append((group, material, []))
        self.groups[-1][2].append(poly)

    def polygon_towards(self, group, material, poly, point):
        """Adds `poly` facing towards `point` (e.g. the room's centre)."""
        c = [sum(p[k] for p in poly) / len(poly) for k in range(3)]
        self.polygon(group, material, poly, sub(point, c))

    def polygon_away(self, group, material, poly, point):
        c = [sum(p[k] for p in poly) / len(poly) for k in range(3)]
        self.polygon(group, material, poly, sub(c, point))

    def write(self, obj_path, mtl_name, header, digits=None):
        """Writes the OBJ and its MTL. Vertices are welded at 1e-9 and written with 6 decimals,
        or welded and written with `digits` decimals if given."""
        weld, fmt = (9, "v %.6f %.6f %.6f") if digits is None else (digits, "v" + " %%.%df" % digits * 3)
        index = {}
        lines = ["# " + h for h in header.splitlines()] + ["mtllib " + mtl_name]
        faces = []
        for group, material, polys in self.groups:
            faces.append("g " + group)
            faces.append("usemtl " + material)
            for poly in polys:
                ids = []
                for p in poly:
                    key = tuple(round(c, weld) for c in p)
                    if key not in index:
                        index[key] = len(index) + 1
                        lines.append(fmt % key)
                    ids.append(str(index[key]))
                faces.append("f " + " ".join(ids))
        with open(obj_path, "w") as f:
            f.write("\n".join(lines + faces) + "\n")
        mtl = ["# " + h for h in header.splitlines()]
        for name, m in self.materials.items():
            mtl.append("newmtl " + name)
            for key in ("Kd", "Ke", "Ks"):
                if m[key] is not None:
                    mtl.append("%s %.4f %.4f %.4f" % (key, *m[key]))
            for key in ("Ns", "Ni", "d"):
                if m[key] is not None:
                    mtl.append("%s %.4f" % (key, m[key]))
        with open(os.path.join(os.path.dirname(os.path.abspath(obj_path)), mtl_name), "w") as f:
            f.write("\n".join(mtl) + "\n")


def box_sides(writer, group, material, corners_xz, y0, y1, top=True, bottom=False):
    """A prism: vertical sides between y0 and y1 over the 2D polygon `corners_xz`, its top
    (facing up) if `top`, and its bottom (facing down) if `bottom`. Every face faces out."""
    cx = sum(c[0] for c in corners_xz) / len(corners_xz)
    cz = sum(c[1] for c in corners_xz) / len(corners_xz)
    centre = [cx, (y0 + y1) / 2, cz]
    n = len(corners_xz)
    for i in range(n):
        a, b = corners_xz[i], corners_xz[(i + 1) % n]
        writer.polygon_away(group, material,
                            [[a[0], y0, a[1]], [b[0], y0, b[1]], [b[0], y1, b[1]], [a[0], y1, a[1]]], centre)
    if top:
        writer.polygon(group, material, [[c[0], y1, c[1]] for c in corners_xz], [0, 1, 0])
    if bottom:
        writer.polygon(group, material, [[c[0], y0, c[1]] for c in corners_xz], [0, -1, 0])


def axis_box(writer, group, material, x0, x1, y0, y1, z0, z1, top=True, bottom=False):
    """An axis-aligned box [x0,x1] x [y0,y1] x [z0,z1], faces out (see box_sides)."""
    box_sides(writer, group, material, [(x0, z0), (x1, z0), (x1, z1), (x0, z1)], y0, y1, top, bottom)


def rect_with_hole(outer, hole):
    """Splits an axis-aligned rectangle [u0,u1]x[v0,v1] minus a hole into 4 rectangles."""
    (u0, u1, v0, v1), (h0, h1, k0, k1) = outer, hole
    return [(u0, h0, v0, v1), (h1, u1, v0, v1), (h0, h1, v0, k0), (h0, h1, k1, v1)]


def rect_with_holes(outer, holes):
    """Splits an axis-aligned rectangle [u0,u1]x[v0,v1] minus non-overlapping rectangular
    holes [h0,h1]x[k0,k1] into rectangles: strips in u between the holes' edges, each cut
    around the holes that span it. Empty rectangles (a hole on the border) are left out."""
    u0, u1, v0, v1 = outer
    us = sorted({u0, u1} | {h[0] for h in holes} | {h[1] for h in holes})
    rects = []
    for a, b in zip(us, us[1:]):
        v = v0
        for k0, k1 in sorted((h[2], h[3]) for h in holes if h[0] <= a and h[1] >= b):
            if k0 > v:
                rects.append((a, b, v, k0))
            v = max(v, k1)
        if v < v1:
            rects.append((a, b, v, v1))
    return rects


def icosphere(writer, group, material, centre, radius, subdivisions=3):
    """A sphere of 20 * 4**subdivisions triangles (an icosahedron, each face split into four
    `subdivisions` times, vertices pushed out to the sphere), every face facing out."""
    t = (1.0 + 5.0 ** 0.5) / 2.0
    verts = [[-1, t, 0], [1, t, 0], [-1, -t, 0], [1, -t, 0], [0, -1, t], [0, 1, t], [0, -1, -t], [0, 1, -t],
             [t, 0, -1], [t, 0, 1], [-t, 0, -1], [-t, 0, 1]]
    faces = [(0, 11, 5), (0, 5, 1), (0, 1, 7), (0, 7, 10), (0, 10, 11), (1, 5, 9), (5, 11, 4), (11, 10, 2),
             (10, 7, 6), (7, 1, 8), (3, 9, 4), (3, 4, 2), (3, 2, 6), (3, 6, 8), (3, 8, 9), (4, 9, 5), (2, 4, 11),
             (6, 2, 10), (8, 6, 7), (9, 8, 1)]

    def unit(p):
        n = dot(p, p) ** 0.5
        return [c / n for c in p]

    verts = [unit(v) for v in verts]
    for _ in range(subdivisions):
        cache = {}

        def midpoint(a, b):
            key = (min(a, b), max(a, b))
            if key not in cache:
                verts.append(unit([(verts[a][k] + verts[b][k]) / 2 for k in range(3)]))
                cache[key] = len(verts) - 1
            return cache[key]

        split = []
        for a, b, c in faces:
            ab, bc, ca = midpoint(a, b), midpoint(b, c), midpoint(c, a)
            split += [(a, ab, ca), (b, bc, ab), (c, ca, bc), (ab, bc, ca)]
        faces = split
    for f in faces:
        tri = [[centre[k] + radius * verts[i][k] for k in range(3)] for i in f]
        writer.polygon_away(group, material, tri, centre)
