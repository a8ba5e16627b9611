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
from objwriter import ObjWriter  # noqa: E402
from cornell import materials, room_and_blocks  # noqa: E402

w = ObjWriter()
materials(w)
room_and_blocks(w)

w.write(os.path.join(here, "cornell_box.obj"), "cornell_box.mtl",
        "The Cornell Box, from the Cornell Program of Computer Graphics' measured data.\n"
        "Units: millimetres (the scene file scales by 0.001). Made by make_cornell_box.py.")
