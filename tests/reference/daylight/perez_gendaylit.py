#!/usr/bin/env python3
"""Reference values of the Perez all-weather sky from Radiance's gendaylit (2.5, from
pyradiance): for hours of given direct normal and diffuse horizontal irradiance, the sun's
altitude, the clearness ε and brightness Δ, the five Perez parameters a…e, and the direct
normal and diffuse horizontal illuminances that Perez et al. (1990)'s efficacies give.

gendaylit's -O 2 output is in cd/m²: the sun's radiance over its solid angle (a 0.533° disc)
is the direct normal illuminance; the sky's luminance is perezlum.cal's A1 × (1 + a exp(b /
cos Z)) (1 + c exp(d γ) + e cos² γ), cos Z held at 0.01 and above, and this script integrates
it over the hemisphere (midpoint rule, 360 × 1440) for the diffuse horizontal illuminance.
gendaylit normalises that sky by its own quadrature, which leaves its integral 0.2–2 % off
the illuminance its efficacy gives; so the diffuse illuminance is also taken from gendaymtx
(-s -c 1 1 1 -m 1 on a one-hour weather tape), which normalises its 145 patches exactly:
E_dh = 179 lm/W × Σ L_p sin(altitude_p) Ω_p.
gendaylit 2.5 takes the precipitable water as 2 cm (a dew point of 10.974 °C in Perez's
formula W = exp(0.07 T_d − 0.075)).

Run:  python3 perez_gendaylit.py > perez_gendaylit.txt   (needs pip install pyradiance)
"""
import math
import os
import subprocess

import pyradiance

BIN = os.path.join(os.path.dirname(pyradiance.__file__), "bin")
ENV = dict(os.environ, RAYPATH=os.path.join(os.path.dirname(pyradiance.__file__), "lib"))

# month, day, hour (local standard time), direct normal W/m², diffuse horizontal W/m²
CASES = [
    (1, 15, 12.0, 0.0, 80.0),
    (2, 10, 9.5, 20.0, 150.0),
    (3, 21, 12.0, 150.0, 200.0),
    (4, 12, 15.0, 300.0, 180.0),
    (5, 3, 8.0, 450.0, 120.0),
    (6, 21, 12.0, 600.0, 120.0),
    (7, 9, 17.5, 500.0, 60.0),
    (8, 28, 11.0, 850.0, 90.0),
    (9, 30, 13.0, 700.0, 140.0),
    (10, 20, 10.0, 250.0, 260.0),
    (11, 5, 14.0, 60.0, 210.0),
    (12, 21, 12.0, 780.0, 50.0),
]
SUN_SR = 2 * math.pi * (1 - math.cos(math.radians(0.533 / 2)))


def run(month, day, hour, dn, dh):
    cmd = [os.path.join(BIN, "gendaylit"), str(month), str(day), str(hour), "-a", "48", "-o", "-11", "-m", "-15",
           "-W", str(dn), str(dh), "-O", "2"]
    out = subprocess.run(cmd, capture_output=True, text=True, env=ENV, check=True).stdout.split("\n")
    eps = delta = None
    sun_l = 0.0
    sun_z = None
    for i, line in enumerate(out):
        if line.startswith("# epsilon"):
            eps, delta = (float(x) for x in line.split(":")[1].split()[:2])
        if line.startswith("void light solar"):
            sun_l = float(out[i + 3].split()[1])
        if line.startswith("solar source sun"):
            sun_z = float(out[i + 3].split()[3])
        if line.startswith("void brightfunc skyfunc"):
            v = [float(x) for x in out[i + 3].split()[1:]]
            ground, params, z = v[1], v[2:7], v[9]
    if sun_z is None:
        sun_z = z
    alt = math.degrees(math.asin(sun_z))
    e_dn = sun_l * SUN_SR
    e_dh = diffuse_illuminance(v[0], params, v[7:10])
    return alt, eps, delta, params, e_dn, e_dh


def gendaymtx_diffuse(month, day, hour, dn, dh):
    tape = ("place test\nlatitude 48\nlongitude -11\ntime_zone -15\nsite_elevation 0\n"
            f"weather_data_file_units 1\n{month} {day} {hour} {dn} {dh}\n")
    out = subprocess.run([os.path.join(BIN, "gendaymtx"), "-s", "-c", "1", "1", "1", "-m", "1"], input=tape,
                         capture_output=True, text=True, env=ENV, check=True).stdout.split("\n")
    rows = []
    for line in out:
        try:
            rgb = [float(x) for x in line.split()]
        except ValueError:
            continue
        if len(rgb) == 3:
            rows.append(rgb[1])
    assert len(rows) == 146, len(rows)
    counts = [30, 30, 24, 24, 18, 12, 6]
    alpha = (math.pi / 2) / 7.5
    total, p = 0.0, 1
    for i, n in enumerate(counts):
        dom = 2 * math.pi * (math.sin(alpha * (i + 1)) - math.sin(alpha * i)) / n
        for _ in range(n):
            total += rows[p] * math.sin(alpha * (i + 0.5)) * dom
            p += 1
    total += rows[145] * 1.0 * 2 * math.pi * (1 - math.cos(alpha * 0.5))
    return 179 * total


def diffuse_illuminance(a1, p, sun):
    a, b, c, d, e = p
    nz, na = 360, 1440
    total = 0.0
    for i in range(nz):
        z = (i + 0.5) * (math.pi / 2) / nz
        cz, sz = math.cos(z), math.sin(z)
        grad = 1 + a * math.exp(b / max(cz, 0.01))
        w = cz * sz * (math.pi / 2 / nz) * (2 * math.pi / na)
        row = 0.0
        for k in range(na):
            az = (k + 0.5) * 2 * math.pi / na
            x, y = sz * math.sin(az), sz * math.cos(az)
            cg = max(-1.0, min(1.0, x * sun[0] + y * sun[1] + cz * sun[2]))
            row += 1 + c * math.exp(d * math.acos(cg)) + e * cg * cg
        total += w * grad * row
    return a1 * total


def main():
    print("# month day hour direct_normal_w_m2 diffuse_horizontal_w_m2 altitude_deg epsilon delta a b c d e "
          "direct_normal_lx diffuse_horizontal_lx diffuse_horizontal_lx_gendaymtx   (gendaylit 2.5 -a 48 -o -11 -m -15 "
          "-W dn dh -O 2; gendaymtx -s -m 1)")
    for m, d, h, dn, dh in CASES:
        alt, eps, delta, p, e_dn, e_dh = run(m, d, h, dn, dh)
        print(f"{m} {d} {h} {dn} {dh} {alt:.5f} {eps:.4f} {delta:.4f} " + " ".join(f"{x:.6f}" for x in p) +
              f" {e_dn:.1f} {e_dh:.1f} {gendaymtx_diffuse(m, d, h, dn, dh):.1f}")


if __name__ == "__main__":
    main()
