#!/usr/bin/env python3
"""Renders the independent reference for lightwell's Cornell Box comparison with Mitsuba 3
(scalar_rgb variant, CPU path tracer), and writes it to tests/reference/cornell/:

- reference.json: the mean radiance (cd/m² per RGB channel) of every surface as the
  published camera sees it, with its standard error, the sample counts, the image sizes,
  the Mitsuba version and the time it took;
- mask.exr: per pixel, the index of the surface seen there (-1 at edges and where
  surfaces meet, so that a mask pixel is wholly one surface); the index is the position
  of the surface in reference.json's "surfaces" list;
- radiance64.exr: a 64 x 64 radiance image (cd/m² per channel).

The scene is lightwell's own data/cornell-box: the same OBJ (millimetres, scaled to metres),
the same RGB reflectances, the light's radiance (17, 12, 4) cd/m² per channel, which is
lightwell's exitance π·(17, 12, 4) lm/m² (data/cornell-box/scene.json) divided by π, and the
published camera. The light reflects too (its diffuser's reflectance, 0.78), as in
lightwell. The blocks are split into their faces, each a surface of its own.

Run it on purpose to regenerate the data (several minutes on 2 cores):

    pip install mitsuba
    python3 tests/reference/make_cornell_reference.py [--spp 1024] [--size 256]

The tests compare against the committed data and need no Mitsuba.
"""
import argparse
import json
import math
import os
import sys
import tempfile
import time

import mitsuba as mi
import numpy as np

mi.set_variant("scalar_rgb")

here = os.path.dirname(os.path.abspath(__file__))
root = os.path.normpath(os.path.join(here, "..", ".."))
OBJ = os.path.join(root, "data", "cornell-box", "cornell_box.obj")
OUT = os.path.join(here, "cornell")

REFLECTANCE = {"white": (0.725, 0.71, 0.68), "red": (0.63, 0.065, 0.05), "green": (0.14, 0.45, 0.091),
               "light": (0.78, 0.78, 0.78)}
LIGHT_RADIANCE = (17.0, 12.0, 4.0)  # cd/m² per channel; lightwell's exitance / π
CAMERA = dict(origin=(0.278, 0.273, -0.8), target=(0.278, 0.273, 0.0), up=(0, 1, 0), fov=39.3077)


def read_obj(path):
    """Faces of lightwell's bundled OBJ by (group, material), in metres."""
    verts, faces, group, mat = [], [], None, None
    with open(path) as f:
        for line in f:
            t = line.split()
            if not t or t[0].startswith("#"):
                continue
            if t[0] == "v":
                verts.append([0.001 * float(x) for x in t[1:4]])
            elif t[0] == "g":
                group = t[1]
            elif t[0] == "usemtl":
                mat = t[1]
            elif t[0] == "f":
                faces.append((group, mat, [verts[int(x.split("/")[0]) - 1] for x in t[1:]]))
    return faces


def normal(poly):
    n = [0.0, 0.0, 0.0]
    for i, p in enumerate(poly):
        q = poly[(i + 1) % len(poly)]
        n[0] += (p[1] - q[1]) * (p[2] + q[2])
        n[1] += (p[2] - q[2]) * (p[0] + q[0])
        n[2] += (p[0] - q[0]) * (p[1] + q[1])
    s = math.sqrt(sum(c * c for c in n))
    return [c / s for c in n]


def surfaces_of(faces):
    """Surface name -> (material, polygons). Blocks split by face: <block>_top, <block>_side<k>."""
    out = {}
    for group, mat, poly in faces:
        name = group
        if group.endswith("_block"):
            n = normal(poly)
            name = group + ("_top" if n[1] > 0.9 else "_side%d" % (sum(1 for k in out if k.startswith(group + "_side"))))
        out.setdefault(name, (mat, []))[1].append(poly)
    return out


def write_obj(path, polys):
    with open(path, "w") as f:
        k = 1
        for poly in polys:
            for p in poly:
                f.write("v %.9f %.9f %.9f\n" % tuple(p))
            f.write("f " + " ".join(str(k + i) for i in range(len(poly))) + "\n")
            k += len(poly)


def scene_dict(surfaces, tmp, integrator, size, spp, seed=0):
    d = {"type": "scene", "integrator": integrator,
         "camera": {"type": "perspective", "fov": CAMERA["fov"], "fov_axis": "y",
                    "to_world": mi.ScalarTransform4f().look_at(origin=CAMERA["origin"], target=CAMERA["target"],
                                                               up=CAMERA["up"]),
                    "film": {"type": "hdrfilm", "width": size, "height": size, "pixel_format": "rgb",
                             "rfilter": {"type": "box"}},
                    "sampler": {"type": "independent", "sample_count": spp, "seed": seed}}}
    for i, (name, (mat, polys)) in enumerate(surfaces.items()):
        path = os.path.join(tmp, "%02d_%s.obj" % (i, name))
        write_obj(path, polys)
        shape = {"type": "obj", "filename": path, "face_normals": True,
                 "bsdf": {"type": "twosided", "bsdf": {"type": "diffuse",
                                                       "reflectance": {"type": "rgb", "value": REFLECTANCE[mat]}}}}
        if mat == "light":
            shape["emitter"] = {"type": "area", "radiance": {"type": "rgb", "value": LIGHT_RADIANCE}}
        d["%02d_%s" % (i, name)] = shape
    return d


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--spp", type=int, default=1024, help="samples per pixel of the surface-mean render")
    ap.add_argument("--size", type=int, default=256, help="width and height of the surface-mean render")
    ap.add_argument("--spp64", type=int, default=4096, help="samples per pixel of the 64 x 64 image")
    ap.add_argument("--mask-passes", type=int, default=8)
    args = ap.parse_args()
    os.makedirs(OUT, exist_ok=True)
    surfaces = surfaces_of(read_obj(OBJ))
    names = list(surfaces)
    path = {"type": "path", "max_depth": 65, "rr_depth": 65}
    t0 = time.time()
    with tempfile.TemporaryDirectory() as tmp:
        # Masks: shape index at single samples in several passes; a pixel counts only where
        # every pass saw the same shape (edges and corners drop out).
        # Masks: the shape index at single samples in several passes; a pixel counts only
        # where every pass saw the same shape, so edges and corners drop out. (optimize=False
        # keeps Mitsuba from merging shapes of equal BSDFs into one.)
        mask = None
        for p in range(args.mask_passes):
            aov = {"type": "aov", "aovs": "si:shape_index"}
            sc = mi.load_dict(scene_dict(surfaces, tmp, aov, args.size, 1, seed=p), optimize=False)
            si = np.array(mi.render(sc, spp=1, seed=p))[..., 0]
            si = np.where(si == np.round(si), np.round(si), -1).astype(int)
            mask = si if mask is None else np.where(mask == si, mask, -1)
        sc = mi.load_dict(scene_dict(surfaces, tmp, path, args.size, args.spp), optimize=False)
        # Which shape an AOV index names: cast the camera ray through a pixel of each index
        # and read the id of the shape it hits (our surface's number is the id's prefix).
        sensor = sc.sensors()[0]
        surface_of_index = {}
        for v in np.unique(mask[mask >= 0]):
            ys, xs = np.nonzero(mask == v)
            y, x = int(ys[len(ys) // 2]), int(xs[len(xs) // 2])
            ray, _ = sensor.sample_ray(0.0, 0.5, mi.ScalarPoint2f((x + 0.5) / args.size, (y + 0.5) / args.size),
                                       mi.ScalarPoint2f(0.5, 0.5))
            hit = sc.ray_intersect(ray)
            surface_of_index[int(v)] = int(hit.shape.id().split("_", 1)[0]) if hit.is_valid() else -1
        img = np.array(mi.render(sc, spp=args.spp))
        t_main = time.time() - t0
        sc64 = mi.load_dict(scene_dict(surfaces, tmp, path, 64, args.spp64), optimize=False)
        img64 = np.array(mi.render(sc64, spp=args.spp64))
        t_all = time.time() - t0
    mask = np.vectorize(lambda v: surface_of_index.get(int(v), -1) if v >= 0 else -1)(mask)
    result = {"renderer": "Mitsuba %s, scalar_rgb, path tracer max_depth 65 (no Russian roulette before 65)" % mi.__version__,
              "camera": CAMERA, "light_radiance_cd_m2": LIGHT_RADIANCE, "reflectance": REFLECTANCE,
              "size": args.size, "spp": args.spp, "size64": 64, "spp64": args.spp64,
              "mask_passes": args.mask_passes, "seconds": round(t_all, 1), "seconds_surface_render": round(t_main, 1),
              "surfaces": []}
    for k, n in enumerate(names):
        px = img[mask == k]
        entry = {"name": n, "pixels": int(px.shape[0])}
        if px.shape[0]:
            mean = px.mean(axis=0)
            # Pixels are independent estimates: the standard error of the mean is σ/√n (σ also
            # holds the surface's real variation, so this bounds the noise from above).
            err = px.std(axis=0, ddof=1) / np.sqrt(px.shape[0]) if px.shape[0] > 1 else mean * 0
            entry["mean_radiance_cd_m2"] = [float(v) for v in mean]
            entry["stderr_cd_m2"] = [float(v) for v in err]
            # The Monte Carlo noise alone: half the mean squared difference of horizontally
            # adjacent pixels of the surface estimates the per-pixel noise variance (the smooth
            # variation across the surface cancels), and the mean's noise is that over √n.
            pair = (mask[:, :-1] == k) & (mask[:, 1:] == k)
            d = (img[:, 1:] - img[:, :-1])[pair]
            if d.shape[0] > 1:
                noise = np.sqrt(0.5 * (d ** 2).mean(axis=0)) / np.sqrt(px.shape[0])
                entry["mc_noise_cd_m2"] = [float(v) for v in noise]
                entry["mc_noise_relative"] = float((noise / np.maximum(mean, 1e-30)).max())
            entry["mean_luminance_cd_m2"] = float(0.2126 * mean[0] + 0.7152 * mean[1] + 0.0722 * mean[2])
        result["surfaces"].append(entry)
    with open(os.path.join(OUT, "reference.json"), "w") as f:
        json.dump(result, f, indent=1)
        f.write("\n")
    mi.Bitmap(mask.astype(np.float32)[..., None]).write(os.path.join(OUT, "mask.exr"))
    mi.Bitmap(img64.astype(np.float32)).write(os.path.join(OUT, "radiance64.exr"))
    print("wrote %s in %.0f s" % (OUT, t_all))
    for e in result["surfaces"]:
        print("%-20s %6d px  L = %s  noise %s" % (e["name"], e["pixels"], e.get("mean_luminance_cd_m2"),
                                                  e.get("mc_noise_relative")))


if __name__ == "__main__":
    sys.exit(main())
