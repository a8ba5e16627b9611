"""`lightwell plot`: the office's isolux plan as SVG and PNG (docs/plans.md). The contour
lines must lie where an independent interpolation of grids/work_plane.csv puts their values,
within half a grid cell; the SVG must parse as XML and carry the title block's figures as
text."""

import csv
import json
import math
import struct
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest

SVG = "{http://www.w3.org/2000/svg}"


@pytest.fixture(scope="module")
def office(cli, data, tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("plot") / "office"
    cli("solve", data / "office" / "scene.json", "-o", out)
    return out


def read_grid(path: Path):
    with open(path) as f:
        rows = list(csv.DictReader(f))
    xyz = np.array([[float(r["x"]), float(r["y"]), float(r["z"])] for r in rows])
    return xyz, np.array([float(r["E_lx"]) for r in rows])


class Bilinear:
    """Bilinear interpolation of a rectangular lattice of points in the x-z plane, written
    apart from lightwell's (which triangulates the points, VTK's Delaunay, and interpolates
    linearly on the triangles)."""

    def __init__(self, xyz, e):
        self.xs = np.unique(np.round(xyz[:, 0], 9))
        self.zs = np.unique(np.round(xyz[:, 2], 9))
        assert len(self.xs) * len(self.zs) == len(e), "not a rectangular lattice"
        self.e = np.zeros((len(self.xs), len(self.zs)))
        for (x, _, z), v in zip(xyz, e):
            self.e[np.searchsorted(self.xs, round(x, 9)), np.searchsorted(self.zs, round(z, 9))] = v
        self.cell = min(np.diff(self.xs).min(), np.diff(self.zs).min())

    def inside(self, x, z):
        return self.xs[0] <= x <= self.xs[-1] and self.zs[0] <= z <= self.zs[-1]

    def __call__(self, x, z):
        x = min(max(x, self.xs[0]), self.xs[-1])
        z = min(max(z, self.zs[0]), self.zs[-1])
        i = min(max(np.searchsorted(self.xs, x) - 1, 0), len(self.xs) - 2)
        j = min(max(np.searchsorted(self.zs, z) - 1, 0), len(self.zs) - 2)
        s = (x - self.xs[i]) / (self.xs[i + 1] - self.xs[i])
        t = (z - self.zs[j]) / (self.zs[j + 1] - self.zs[j])
        e = self.e
        return ((1 - s) * (1 - t) * e[i, j] + s * (1 - t) * e[i + 1, j] + (1 - s) * t * e[i, j + 1] +
                s * t * e[i + 1, j + 1])


def frame(root):
    g = root.find(f".//{SVG}g[@id='plan']")
    vec = lambda k: np.array([float(v) for v in g.get(k).split()])
    return vec("data-origin-m"), vec("data-u"), vec("data-v"), float(g.get("data-px-per-m")), vec("data-origin-px")


def test_svg_contours_lie_where_an_independent_interpolation_puts_them(cli, office):
    svg = office / "plan.svg"
    cli("plot", office, "--grid", "work_plane", "-o", svg)
    root = ET.parse(svg).getroot()  # parses as XML
    assert root.tag == f"{SVG}svg"
    origin, u, v, s, opx = frame(root)
    f = Bilinear(*read_grid(office / "grids" / "work_plane.csv"))
    lines = root.findall(f".//{SVG}polyline[@class='isolux']")
    levels = sorted({float(p.get("data-lx")) for p in lines})
    assert levels == [150, 200, 250, 300], levels  # round values inside E_min 144, E_max 327
    half = f.cell / 2
    checked = worst = 0
    for line in lines:
        level = float(line.get("data-lx"))
        for pair in line.get("points").split():
            x, y = map(float, pair.split(","))
            p = origin + ((x - opx[0]) * u + (opx[1] - y) * v) / s
            if not f.inside(p[0], p[2]):
                continue
            # Within half a cell of p, the independent interpolation takes the value: its
            # range over the disc of radius half a cell brackets the level.
            ring = [f(p[0] + r * math.cos(a), p[2] + r * math.sin(a))
                    for r in np.linspace(0, half, 9) for a in np.linspace(0, 2 * math.pi, 48, endpoint=False)]
            assert min(ring) <= level <= max(ring), (level, p, min(ring), max(ring))
            # How far off, in cells: the level's distance from the value at p over the gradient.
            g = (f(p[0] + 1e-4, p[2]) - f(p[0] - 1e-4, p[2]), f(p[0], p[2] + 1e-4) - f(p[0], p[2] - 1e-4))
            grad = math.hypot(*g) / 2e-4
            if grad > 0:
                worst = max(worst, abs(f(p[0], p[2]) - level) / grad / f.cell)
            checked += 1
    print(f"{checked} contour points checked; worst offset {worst:.3f} cell")
    assert checked >= 50


def test_svg_title_block_holds_the_reports_figures_as_text(cli, office):
    svg = office / "plan.svg"
    cli("plot", office, "--grid", "work_plane", "-o", svg)
    root = ET.parse(svg).getroot()
    texts = [t.text for t in root.iter(f"{SVG}text")]
    grid = json.loads((office / "report.json").read_text())["grids"][0]
    figures = " ".join(t for t in texts if t)
    assert f"E_avg {grid['E_avg_lx']:.0f} lx" in figures, figures
    assert f"E_min {grid['E_min_lx']:.0f} lx" in figures
    assert f"E_max {grid['E_max_lx']:.0f} lx" in figures
    assert f"U0 = E_min/E_avg {grid['U0']:.2f}" in figures
    assert "maintenance factor 0.80" in figures  # the office's luminaires (scene.json)
    assert "office" in figures and "work_plane" in figures
    labels = [t.text for t in root.iter(f"{SVG}text") if t.get("class") == "label"]
    assert set(labels) <= {"150", "200", "250", "300"} and len(labels) >= 3, labels
    # The room's outline: the walls cut at 0.8 m, a 6 × 4 m rectangle.
    origin, u, v, s, opx = frame(root)
    xs, zs = [], []
    for line in root.find(f".//{SVG}g[@id='outline']"):
        for k in ("1", "2"):
            x, y = float(line.get("x" + k)), float(line.get("y" + k))
            p = origin + ((x - opx[0]) * u + (opx[1] - y) * v) / s
            xs.append(p[0])
            zs.append(p[2])
    assert min(xs) == pytest.approx(0, abs=0.02) and max(xs) == pytest.approx(6, abs=0.02)
    assert min(zs) == pytest.approx(0, abs=0.02) and max(zs) == pytest.approx(4, abs=0.02)
    assert len(root.findall(f".//{SVG}g[@class='luminaire']")) == 2  # the office's two luminaires


def test_png_and_every_grid_to_the_folder(cli, office):
    png = office / "plan.png"
    cli("plot", office, "-o", png, "--width", "900")
    head = png.read_bytes()[:24]
    assert head[:8] == b"\x89PNG\r\n\x1a\n"
    width, height = struct.unpack(">II", head[16:24])
    assert width == 900 and 400 < height < 1100
    r = cli("plot", office)
    assert (office / "grids" / "work_plane.plan.png").exists() and (office / "grids" / "work_plane.plan.svg").exists()


def test_bad_requests_fail_with_a_message(cli, office, tmp_path):
    r = cli("plot", office, "--grid", "nowhere", "-o", tmp_path / "x.svg", check=False)
    assert r.returncode != 0 and "no grid named 'nowhere' (the solution has: work_plane)" in r.stderr, r.stderr
    r = cli("plot", office, "-o", tmp_path / "x.jpg", check=False)
    assert r.returncode != 0 and ".svg or .png" in r.stderr, r.stderr
    r = cli("plot", tmp_path, check=False)
    assert r.returncode != 0 and "solution.lwb" in r.stderr, r.stderr
    assert not list(tmp_path.iterdir())


def test_the_package_draws_the_same_plan(cli, office, tmp_path):
    import lightwell

    cli("plot", office, "--grid", "work_plane", "-o", tmp_path / "cli.svg", "--levels", "180", "260")
    written = lightwell.plot(office, "work_plane", tmp_path / "py.svg", levels_lx=[180, 260])
    assert written == [str(tmp_path / "py.svg")]
    assert (tmp_path / "py.svg").read_bytes() == (tmp_path / "cli.svg").read_bytes()
    root = ET.parse(tmp_path / "py.svg").getroot()
    assert sorted({float(p.get("data-lx")) for p in root.iter(f"{SVG}polyline")}) == [180, 260]
    with pytest.raises(lightwell.InputError) as e:
        lightwell.plot(office, "nowhere", tmp_path / "x.svg")
    assert "no grid named 'nowhere'" in str(e.value)
    with pytest.raises(ValueError):
        lightwell.plot(office, width=10)
