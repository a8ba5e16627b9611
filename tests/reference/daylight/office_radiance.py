#!/usr/bin/env python3
"""Radiance's daylight factors of data/office under the CIE overcast sky, for
tests/solver/daylight_office_test.cpp (its output is office_radiance_df.csv).

The office (6 x 4 x 3 m, y up, a 2.4 x 1.5 m window opening in its east wall, no glass) is
converted with obj2rad, its MTL colours become plastic (no specularity), and the scene is
turned z-up (xform -rx 90). The sky is `gensky 3 21 12 -c` (the CIE overcast sky of 1955, Moon and
Spencer's, which lightwell calls "moon-spencer"; the date only places a sun it does not use) with a horizontal diffuse illuminance of
10,000 lx (-B 10000/179) and ground reflectance 0.2, with the usual sky_glow and ground_glow
sources. rtrace -I -ab 12 -ad 4096 -as 1024 -aa 0.05 -ar 256 -lw 1e-5 (two processes) gives the irradiance
at the work-plane grid of data/office/scene.json, and DF = 179 x (0.265 R + 0.670 G +
0.065 B) / 10,000 lx. Radiance comes from pyradiance's binaries (pip install pyradiance).

Run it from anywhere: python3 tests/reference/daylight/office_radiance.py
"""
import json
import os
import subprocess
import sys
import tempfile

import pyradiance

here = os.path.dirname(os.path.abspath(__file__))
root = os.path.normpath(os.path.join(here, "..", "..", ".."))
office = os.path.join(root, "data", "office")
bin_dir = os.path.join(os.path.dirname(pyradiance.__file__), "bin")
os.environ["RAYPATH"] = "." + os.pathsep + os.path.join(os.path.dirname(pyradiance.__file__), "lib")
E_H = 10000.0  # lx


def run(args, stdin=None):
    return subprocess.run([os.path.join(bin_dir, args[0])] + args[1:], input=stdin, capture_output=True,
                          check=True, text=True).stdout


def materials():
    out, name = [], None
    for line in open(os.path.join(office, "office.mtl")):
        f = line.split()
        if not f:
            continue
        if f[0] == "newmtl":
            name = f[1]
        elif f[0] == "Kd":
            out.append(f"void plastic {name}\n0\n0\n5 {f[1]} {f[2]} {f[3]} 0 0\n")
    return "".join(out)


def grid_points():
    scene = json.load(open(os.path.join(office, "scene.json")))
    g = scene["grids"][0]
    o, u, v, (nu, nv) = g["origin_m"], g["u_m"], g["v_m"], g["counts"]
    pts = []
    for j in range(nv):
        for i in range(nu):
            a, b = (i + 0.5) / nu, (j + 0.5) / nv
            pts.append([o[k] + a * u[k] + b * v[k] for k in range(3)])
    return pts


def main():
    with tempfile.TemporaryDirectory() as tmp:
        geom = run(["obj2rad", os.path.join(office, "office.obj")])
        rad = os.path.join(tmp, "office.rad")
        with open(rad, "w") as f:
            f.write(materials())
            f.write(run(["xform", "-rx", "90"], stdin=geom))
        sky = os.path.join(tmp, "sky.rad")
        with open(sky, "w") as f:
            f.write(run(["gensky", "3", "21", "12", "-c", "-B", f"{E_H / 179:.6f}", "-g", "0.2"]))
            f.write("skyfunc glow sky_glow\n0\n0\n4 1 1 1 0\nsky_glow source sky\n0\n0\n4 0 0 1 180\n")
            f.write("skyfunc glow ground_glow\n0\n0\n4 1 1 1 0\nground_glow source ground\n0\n0\n4 0 0 -1 180\n")
        octree = os.path.join(tmp, "office.oct")
        with open(octree, "w") as f:
            f.write(subprocess.run([os.path.join(bin_dir, "oconv"), sky, rad], capture_output=True, check=True,
                                   text=False).stdout.decode("latin-1"))
        pts = grid_points()
        # y up -> z up (xform -rx 90): (x, y, z) -> (x, -z, y); the normal +y -> +z.
        rays = "".join(f"{p[0]} {-p[2]} {p[1]} 0 0 1\n" for p in pts)
        out = run(["rtrace", "-n", "2", "-h", "-I", "-ab", "12", "-ad", "4096", "-as", "1024", "-aa", "0.05", "-ar", "256",
                   "-lw", "1e-5", octree], stdin=rays)
        print("# Radiance (pyradiance %s) daylight factors of data/office under gensky -c, made by office_radiance.py"
              % getattr(pyradiance, "__version__", "?"))
        print("x,y,z,DF_percent")
        for p, line in zip(pts, out.strip().splitlines()):
            r, g, b = map(float, line.split()[:3])
            df = 100 * 179 * (0.265 * r + 0.670 * g + 0.065 * b) / E_H
            print(f"{p[0]:.4f},{p[1]:.4f},{p[2]:.4f},{df:.5f}")


if __name__ == "__main__":
    sys.exit(main())
