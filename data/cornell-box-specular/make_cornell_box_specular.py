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
from objwriter import ObjWriter, icosphere  # noqa: E402
from cornell import SHORT_BLOCK, SHORT_BLOCK_TOP_MM, materials, room_and_blocks  # noqa: E402

w = ObjWriter()
materials(w)
w.material("mirror", (0.05, 0.05, 0.05), ks=(0.9, 0.9, 0.9), ns=100000.0)
w.material("glass", (0.02, 0.02, 0.02), ks=(0.0, 0.0, 0.0), ns=100000.0, ni=1.5, d=0.1)
room_and_blocks(w, tall_block_material="mirror")

# The glass sphere: centred over the short block's top, its lowest point 0.1 mm above it.
R = 70.0
cx = sum(c[0] for c in SHORT_BLOCK) / 4
cz = sum(c[1] for c in SHORT_BLOCK) / 4
sphere = ObjWriter()
icosphere(sphere, "glass_sphere", "glass", [cx, 0.0, cz], R, 3)
lowest = min(p[1] for _, _, polys in sphere.groups for poly in polys for p in poly)
icosphere(w, "glass_sphere", "glass", [cx, SHORT_BLOCK_TOP_MM + 0.1 - lowest, cz], R, 3)

w.write(os.path.join(here, "cornell_box_specular.obj"), "cornell_box_specular.mtl",
        "The Cornell Box with a mirror tall block and a glass sphere on the short block.\n"
        "Units: millimetres (the scene file scales by 0.001). Made by make_cornell_box_specular.py.")
