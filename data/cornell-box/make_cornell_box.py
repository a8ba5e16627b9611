#!/usr/bin/env python3
"""Builds data/cornell-box/cornell_box.obj and .mtl from the Cornell Box's published data
(shared/reference/cornell-box.md): the measured quadrilaterals in millimetres, the two
blocks, and the light cut out of the ceiling so that the two never overlap.

Run it from anywhere: python3 data/cornell-box/make_cornell_box.py
"""
import os
import sys

here = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(here, "..", "tools"))
from objwriter import ObjWriter, box_sides, rect_with_hole  # noqa: E402

INSIDE = [278.0, 274.4, 279.6]  # a point inside the box (mm): walls face it

w = ObjWriter()
w.material("white", (0.725, 0.71, 0.68))
w.material("red", (0.63, 0.065, 0.05))
w.material("green", (0.14, 0.45, 0.091))
# The light's own reflectance (its diffuser) as the published data gives it: 0.78.
w.material("light", (0.78, 0.78, 0.78), ke=(17.0, 12.0, 4.0))

w.polygon_towards("floor", "white", [[552.8, 0, 0], [0, 0, 0], [0, 0, 559.2], [549.6, 0, 559.2]], INSIDE)
# The ceiling (x 0..556, z 0..559.2, y 548.8) minus the light's 130 x 105 mm opening.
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
box_sides(w, "short_block", "white", [(130, 65), (82, 225), (240, 272), (290, 114)], 0.0, 165.0)
box_sides(w, "tall_block", "white", [(423, 247), (265, 296), (314, 456), (472, 406)], 0.0, 330.0)

w.write(os.path.join(here, "cornell_box.obj"), "cornell_box.mtl",
        "The Cornell Box, from the Cornell Program of Computer Graphics' measured data.\n"
        "Units: millimetres (the scene file scales by 0.001). Made by make_cornell_box.py.")
