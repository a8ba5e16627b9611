"""lightwell.solve gives exactly what `lightwell solve` writes: the same files, byte for byte,
and arrays that hold the numbers of those files."""

import csv
import json

import numpy as np
import pytest

import lightwell

SCENES = ["cornell-box", "office"]


def read_grid_csv(path):
    with open(path) as f:
        rows = list(csv.DictReader(f))
    return {k: np.array([float(r[k]) for r in rows]) for k in rows[0]}


@pytest.fixture(scope="module", params=SCENES)
def solved(request, data, cli, tmp_path_factory):
    """The scene solved twice: by the command line into cli/, and by the package into py/."""
    scene_file = data / request.param / "scene.json"
    out = tmp_path_factory.mktemp(request.param)
    cli("solve", scene_file, "-o", out / "cli")
    sol = lightwell.solve(lightwell.load(scene_file))
    sol.write(str(out / "py"))
    return sol, out


def test_every_file_is_the_same(solved):
    sol, out = solved
    cli_files = sorted(p.relative_to(out / "cli") for p in (out / "cli").rglob("*") if p.is_file())
    py_files = sorted(p.relative_to(out / "py") for p in (out / "py").rglob("*") if p.is_file())
    assert cli_files == py_files
    assert "report.json" in map(str, cli_files)
    for rel in cli_files:
        if rel.name == "timings.json":  # wall times: the only file that differs from run to run
            continue
        assert (out / "cli" / rel).read_bytes() == (out / "py" / rel).read_bytes(), rel


def test_report_matches_the_solution(solved):
    sol, out = solved
    report = json.loads((out / "cli" / "report.json").read_text())
    assert report["solver"]["method"] == sol.method
    assert report["solver"]["iterations"] == sol.iterations
    assert report["solver"]["residual"] == sol.residual
    assert report["mesh"]["patches"] == sol.patches.stats["patches"]
    assert report["energy_lm"]["emitted"] == sol.energy_lm["emitted"]
    assert json.loads(sol.report_json()) == report
    for g in report["grids"]:
        grid = sol.grids[g["name"]]
        assert g["E_avg_lx"] == grid.Eavg_lx
        assert g["E_min_lx"] == grid.Emin_lx
        assert g["U0"] == grid.U0
        assert g["points"] == len(grid)


def test_grid_arrays_hold_the_csv(solved):
    sol, out = solved
    assert sol.grids, "the scene has grids"
    for name, grid in sol.grids.items():
        c = read_grid_csv(out / "cli" / "grids" / f"{name}.csv")
        # The CSV holds 9 significant digits.
        np.testing.assert_allclose(grid.E_lx, c["E_lx"], rtol=1e-8, atol=1e-9)
        np.testing.assert_allclose(grid.E_direct_lx, c["E_direct_lx"], rtol=1e-8, atol=1e-9)
        np.testing.assert_allclose(grid.E_indirect_lx, c["E_indirect_lx"], rtol=1e-8, atol=1e-9)
        np.testing.assert_allclose(grid.points_m, np.stack([c["x"], c["y"], c["z"]], 1), rtol=1e-8, atol=1e-9)
        np.testing.assert_allclose(grid.normals, np.stack([c["nx"], c["ny"], c["nz"]], 1), atol=1e-9)
        assert grid.E_lx.mean() == pytest.approx(grid.Eavg_lx, rel=1e-12)
        assert grid.csv() == (out / "cli" / "grids" / f"{name}.csv").read_text()


def test_arrays_are_views_of_the_solution(solved):
    sol, _ = solved
    b = sol.radiosity
    n = len(sol.patches)
    assert b.shape == (n, 3) and b.dtype == np.float64
    assert not b.flags.writeable
    assert np.shares_memory(b, sol.radiosity), "a view of the C++ array, not a copy"
    assert sol.illuminance_rgb_lx.shape == (n, 3)
    assert sol.vertex_radiosity.shape == (len(sol.patches.vertices_m), 3)
    y = 0.2126 * sol.illuminance_rgb_lx[:, 0] + 0.7152 * sol.illuminance_rgb_lx[:, 1] + 0.0722 * sol.illuminance_rgb_lx[:, 2]
    np.testing.assert_allclose(sol.illuminance_lx, y, rtol=1e-14)
    # A view outlives the objects it came from.
    grid = next(iter(sol.grids.values()))
    pts = grid.points_m
    del grid
    assert np.isfinite(pts).all()
    # Energy: what the patches absorb is Σ (1 − ρ) A H; the report's balance closes.
    assert sol.energy_lm["balance_relative_error"] < 1e-3


def test_patches_describe_the_mesh(solved):
    sol, _ = solved
    p = sol.patches
    v = p.vertices_m
    f = p.faces
    assert f.min() >= 0 and f.max() < len(v)
    tri = v[f]
    cross = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    np.testing.assert_allclose(0.5 * np.linalg.norm(cross, axis=1), p.area_m2, rtol=1e-9)
    np.testing.assert_allclose(cross / np.linalg.norm(cross, axis=1)[:, None], p.normals, atol=1e-9)
    np.testing.assert_allclose(tri.mean(axis=1), p.centroids_m, atol=1e-12)
    assert p.area_m2.sum() == pytest.approx(p.stats["area_m2"], rel=1e-12)


def test_options_as_on_the_command_line(data, cli, tmp_path):
    scene = data / "cornell-box" / "scene.json"
    cli("solve", scene, "-o", tmp_path / "cli", "--method", "jacobi", "--tolerance", "1e-4", "--rays", "8",
        "--seed", "7", "--max-edge", "0.15")
    sol = lightwell.solve(str(scene), "jacobi", tolerance=1e-4, rays=8, seed=7, max_edge_m=0.15)
    sol.write(str(tmp_path / "py"))
    for name in ("report.json", "solution.lwb"):
        assert (tmp_path / "cli" / name).read_bytes() == (tmp_path / "py" / name).read_bytes(), name
    assert sol.method == "jacobi"
    with pytest.raises(ValueError, match="tolerance"):
        lightwell.solve(str(scene), tolerance=0.9)
    with pytest.raises(ValueError, match="unknown"):
        lightwell.solve(str(scene), "newton")
