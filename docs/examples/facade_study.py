#!/usr/bin/env python3
"""A façade study with lightwell's Python package (docs/python.md): the office of data/office
(6 m × 4 m × 3 m, y up) with a strip window in its east wall, its window-to-wall ratio (WWR)
varied from 10 % to 60 %, each variant solved under the CIE overcast sky (10 000 lx
horizontal, no electric light), and the work plane's mean illuminance and daylight factor
plotted against the WWR into docs/python-facade-study.png.

The room is built from numpy arrays (lightwell.from_arrays): no files. The window is a thin
pane of clear glass (τ = 0.70, no refraction) 3.6 m wide on a 0.8 m sill; its height sets the
WWR of the 4 m × 3 m wall.

    PYTHONPATH=build/python python3 docs/examples/facade_study.py [--out docs/python-facade-study.png]
"""
import argparse
import os
import time

import numpy as np

import lightwell

W, H, D = 6.0, 3.0, 4.0  # the room (m): x east, y up, z north
SILL, WINDOW_WIDTH = 0.8, 3.6  # m
SKY_LX = 10000.0
MATERIALS = {  # the office's reflectances (linear RGB)
    "floor": {"diffuse": [0.26, 0.24, 0.21]},
    "wall": {"diffuse": [0.66, 0.64, 0.59]},
    "ceiling": {"diffuse": [0.83, 0.83, 0.81]},
    "glass": {"diffuse": 0.0, "transmittance": 0.70, "ior": 1.0},
}
NAMES = list(MATERIALS)


class Faces:
    """Quads as two triangles each, counter-clockwise seen from the room."""

    def __init__(self):
        self.v, self.f, self.m = [], [], []

    def quad(self, corners, material):
        n = len(self.v)
        self.v += corners
        self.f += [(n, n + 1, n + 2), (n, n + 2, n + 3)]
        self.m += [NAMES.index(material)] * 2


def office(wwr):
    """The room's arrays for a window-to-wall ratio `wwr` of the east wall (x = W)."""
    h = wwr * D * H / WINDOW_WIDTH  # window height (m)
    z0, z1 = D / 2 - WINDOW_WIDTH / 2, D / 2 + WINDOW_WIDTH / 2
    y0, y1 = SILL, SILL + h
    q = Faces()
    q.quad([(0, 0, 0), (0, 0, D), (W, 0, D), (W, 0, 0)], "floor")  # normal +y
    q.quad([(0, H, 0), (W, H, 0), (W, H, D), (0, H, D)], "ceiling")  # normal -y
    q.quad([(0, 0, 0), (W, 0, 0), (W, H, 0), (0, H, 0)], "wall")  # south, z = 0: +z
    q.quad([(0, 0, D), (0, H, D), (W, H, D), (W, 0, D)], "wall")  # north, z = D: -z
    q.quad([(0, 0, 0), (0, H, 0), (0, H, D), (0, 0, D)], "wall")  # west, x = 0: +x
    # East wall (x = W, normal -x) around the window: four panels, then the pane.
    def east(za, zb, ya, yb, material):
        q.quad([(W, ya, za), (W, ya, zb), (W, yb, zb), (W, yb, za)], material)
    east(0, D, 0, y0, "wall")
    east(0, D, y1, H, "wall")
    east(0, z0, y0, y1, "wall")
    east(z1, D, y0, y1, "wall")
    east(z0, z1, y0, y1, "glass")
    return np.array(q.v, float), np.array(q.f), np.array(q.m)


def variant(wwr):
    v, f, m = office(wwr)
    return lightwell.from_arrays(
        v, f, MATERIALS, m, name=f"office-wwr-{round(100 * wwr)}",
        sky={"type": "overcast", "diffuse_horizontal_lx": SKY_LX, "ground_reflectance": 0.2},
        grids=[{"name": "work_plane", "origin_m": [0.5, 0.8, 0.5], "u_m": [5.0, 0, 0], "v_m": [0, 0, 3.0],
                "counts": [9, 5], "normal": [0, 1, 0]}],
        meshing={"max_edge_m": 0.25})


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    here = os.path.dirname(os.path.abspath(__file__))
    ap.add_argument("--out", default=os.path.join(here, "..", "python-facade-study.png"))
    args = ap.parse_args()
    ratios = np.array([0.10, 0.20, 0.30, 0.40, 0.50, 0.60])
    e_avg, e_min, df_mean = [], [], []
    for wwr in ratios:
        t = time.perf_counter()
        sol = lightwell.solve(variant(wwr))
        wp = sol.grids["work_plane"]
        e_avg.append(wp.Eavg_lx)
        e_min.append(wp.Emin_lx)
        df_mean.append(100 * wp.E_lx.mean() / SKY_LX)
        print(f"WWR {100 * wwr:4.0f} %: {len(sol.patches)} patches, Eavg {wp.Eavg_lx:6.1f} lx, "
              f"Emin {wp.Emin_lx:6.1f} lx, DF {df_mean[-1]:.2f} %, U0 {wp.U0:.2f} ({time.perf_counter() - t:.1f} s)")

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(6.4, 4.0), dpi=120)
    ax.plot(100 * ratios, e_avg, "o-", label="$E_{avg}$")
    ax.plot(100 * ratios, e_min, "s--", label="$E_{min}$")
    ax.set_xlabel("window-to-wall ratio of the east wall (%)")
    ax.set_ylabel("work-plane illuminance (lx)")
    ax.grid(True, alpha=0.3)
    df_axis = ax.secondary_yaxis("right", functions=(lambda e: 100 * e / SKY_LX, lambda d: d * SKY_LX / 100))
    df_axis.set_ylabel("daylight factor (%)")
    ax.axhline(0.02 * SKY_LX, color="grey", lw=0.8, ls=":")
    ax.text(100 * ratios[0], 0.02 * SKY_LX, " DF 2 %", va="bottom", color="grey", fontsize=8)
    ax.set_title("Office 6 × 4 × 3 m, CIE overcast sky 10 klx, glazing τ 0.70", fontsize=10)
    ax.legend(loc="upper left")
    fig.tight_layout()
    fig.savefig(args.out)
    print("wrote", os.path.relpath(args.out))


if __name__ == "__main__":
    main()
