#!/usr/bin/env python3
"""Writes CIE 171:2006 test case 5.8 as a lightwell scene: a 4 m cube, every face of
reflectance rho (default 0.95), an isotropic point source of 10,000 lm at its centre, and a
floor grid at 0.8 m (EN 12464-1 spacing). Its mean indirect illuminance over the faces is
rho Phi / (S_T (1 - rho)), S_T = 96 m² (shared/reference/analytic.md).

    python3 data/cie171-tc58/make_tc58.py OUT_DIR [--rho 0.95] [--max-edge 0.25]
"""
import argparse
import json
import os
import sys

here = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(here, "..", "tools"))
from objwriter import ObjWriter  # noqa: E402

SIDE_M, FLUX_LM = 4.0, 10000.0


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("out_dir")
    ap.add_argument("--rho", type=float, default=0.95)
    ap.add_argument("--max-edge", type=float, default=0.25)
    args = ap.parse_args()
    if not 0 <= args.rho < 1:
        ap.error("rho must lie in [0, 1)")
    w = ObjWriter()
    w.material("wall", [args.rho] * 3)
    s, c = SIDE_M, [SIDE_M / 2] * 3
    faces = {
        "floor": [[0, 0, 0], [s, 0, 0], [s, 0, s], [0, 0, s]],
        "ceiling": [[0, s, 0], [s, s, 0], [s, s, s], [0, s, s]],
        "wall_x0": [[0, 0, 0], [0, s, 0], [0, s, s], [0, 0, s]],
        "wall_x1": [[s, 0, 0], [s, s, 0], [s, s, s], [s, 0, s]],
        "wall_z0": [[0, 0, 0], [s, 0, 0], [s, s, 0], [0, s, 0]],
        "wall_z1": [[0, 0, s], [s, 0, s], [s, s, s], [0, s, s]],
    }
    for name, poly in faces.items():
        w.polygon_towards(name, "wall", poly, c)
    os.makedirs(args.out_dir, exist_ok=True)
    w.write(os.path.join(args.out_dir, "cube.obj"), "cube.mtl",
            "CIE 171:2006 TC 5.8: a 4 m cube of reflectance %g. Made by make_tc58.py. Units: metres." % args.rho)
    scene = {
        "name": "cie171-tc58",
        "comment": "CIE 171 TC 5.8, rho %g: expected mean indirect illuminance %.4f lx over the faces"
                   % (args.rho, args.rho * FLUX_LM / (96 * (1 - args.rho))),
        "geometry": [{"file": "cube.obj"}],
        "lights": [{"name": "source", "position_m": c, "flux_lm": FLUX_LM}],
        "grids": [{"name": "work_plane", "origin_m": [0.5, 0.8, 0.5], "u_m": [3, 0, 0], "v_m": [0, 0, 3],
                   "counts": [6, 6], "normal": [0, 1, 0]}],
        "meshing": {"max_edge_m": args.max_edge},
        "solver": {"method": "auto", "tolerance": 1e-5},
    }
    with open(os.path.join(args.out_dir, "scene.json"), "w") as fh:
        json.dump(scene, fh, indent=1)
        fh.write("\n")


if __name__ == "__main__":
    main()
