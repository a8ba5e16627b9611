#!/usr/bin/env python3
"""Builds data/cornell-box-specular/cornell_box_specular.obj and .mtl: the Cornell Box
(the geometry of data/cornell-box/make_cornell_box.py, from shared/reference/cornell-box.md)
with the tall block a mirror and a glass sphere resting on the short block, for the final
ray-traced pass (docs/render.md).

  mirror  diffuse 0.05, specular 0.9, Blinn-Phong exponent 1e5 (a sharp mirror)
  glass   diffuse 0.02, transmittance 0.9 (MTL d 0.1), index of refraction 1.5, exponent 1e5;
          an icosphere of 1280 faces, radius 70 mm

Run it from anywhere: python3 data/cornell-box-specular/make_cornell_box_specular.py
"""
import os
import sys

here = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(here, "..", "tools"))
from objwriter import ObjWriter, box_sides, icosphere, rect_with_hole  # noqa: E402

INSIDE = [278.0, 274.4, 279.6]  # a point inside the box (mm): walls face it

w = ObjWriter()
w.material("white", (0.725, 0.71, 0.68))
w.material("red", (0.63, 0.065, 0.05))
w.material("green", (0.14, 0.45, 0.091))
w.material("light", (0.78, 0.78, 0.78), ke=(17.0, 12.0, 4.0))
w.material("mirror", (0.05, 0.05, 0.05), ks=(0.9, 0.9, 0.9), ns=100000.0)
w.material("glass", (0.02, 0.02, 0.02), ks=(0.0, 0.0, 0.0), ns=100000.0, ni=1.5, d=0.1)

# The room, as in data/cornell-box/make_cornell_box.py.
w.polygon_towards("floor", "white", [[552.8, 0, 0], [0, 0, 0], [0, 0, 559.2], [549.6, 0, 559.2]], INSIDE)
for (x0, x1, z0, z1) in rect_with_hole((0.0, 556.0, 0.0, 559.2), (213.0, 343.0, 227.0, 332.0)):
    w.polygon_towards("ceiling", "white",
                      [[x0, 548.8, z0], [x1, 548.8, z0], [x1, 548.8, z1], [x0, 548.8, z1]], INSIDE)
w.polygon("light", "light",
          [[343.0, 548.8, 227.0], [343.0, 548.8, 332.0], [213.0, 548.8, 332.0], [213.0, 548.8, 227.0]], [0, -1, 0])
w.polygon_towards("back_wall", "white",
                  [[549.6, 0, 559.2], [0, 0, 559.2], [0, 548.8, 559.2], [556.0, 548.8, 559.2]], INSIDE)
w.polygon_towards("green_wall", "green", [[0, 0, 559.2], [0, 0, 0], [0, 548.8, 0], [0, 548.8, 559.2]], INSIDE)
w.polygon_towards("red_wall", "red",
                  [[552.8, 0, 0], [549.6, 0, 559.2], [556.0, 548.8, 559.2], [556.0, 548.8, 0]], INSIDE)
SHORT = [(130, 65), (82, 225), (240, 272), (290, 114)]
box_sides(w, "short_block", "white", SHORT, 0.0, 165.0)
box_sides(w, "tall_block", "mirror", [(423, 247), (265, 296), (314, 456), (472, 406)], 0.0, 330.0)

# The glass sphere: centred over the short block's top, its lowest point 0.1 mm above it.
R = 70.0
cx = sum(c[0] for c in SHORT) / 4
cz = sum(c[1] for c in SHORT) / 4
sphere = ObjWriter()
icosphere(sphere, "glass_sphere", "glass", [cx, 0.0, cz], R, 3)
lowest = min(p[1] for _, _, polys in sphere.groups for poly in polys for p in poly)
icosphere(w, "glass_sphere", "glass", [cx, 165.1 - lowest, cz], R, 3)

w.write(os.path.join(here, "cornell_box_specular.obj"), "cornell_box_specular.mtl",
        "The Cornell Box with a mirror tall block and a glass sphere on the short block.\n"
        "Units: millimetres (the scene file scales by 0.001). Made by make_cornell_box_specular.py.")
