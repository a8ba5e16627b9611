"""Scenes from numpy arrays and dicts, and the errors that bad ones raise."""

import json

import numpy as np
import pytest

import lightwell


def closed_box(size_m=(1.0, 0.8, 1.2)):
    """A box's 8 corners and 12 triangles, each counter-clockwise seen from inside."""
    a = np.array(size_m)
    v = np.array([[x, y, z] for x in (0, 1) for y in (0, 1) for z in (0, 1)], float) * a
    quads = [(0, 1, 3, 2), (4, 5, 7, 6), (0, 1, 5, 4), (2, 3, 7, 6), (0, 2, 6, 4), (1, 3, 7, 5)]
    faces = []
    centre = a / 2
    for q in quads:
        for tri in ((q[0], q[1], q[2]), (q[0], q[2], q[3])):
            p = v[list(tri)]
            n = np.cross(p[1] - p[0], p[2] - p[0])
            faces.append(tri if n @ (centre - p.mean(0)) > 0 else tri[::-1])
    return v, np.array(faces)


def test_furnace_from_arrays():
    """A closed box whose every face emits E and reflects ρ: B = E / (1 − ρ) on every patch."""
    v, f = closed_box()
    rho, e = 0.5, 100.0
    # Two materials of the same properties, the floor's and the rest, to check the indices.
    face_material = np.array([1 if i in (4, 5) else 0 for i in range(len(f))])
    mats = {"wall": {"diffuse": rho, "emission_lm_m2": e}, "floor": {"diffuse": rho, "emission_lm_m2": e}}
    scene = lightwell.from_arrays(v, f, mats, face_material, meshing={"max_edge_m": 0.3}, name="furnace")
    assert scene.triangles == 12 and scene.input_area_m2 == pytest.approx(2 * (0.8 + 1.2 * 0.8 + 1.2), rel=1e-12)
    sol = lightwell.solve(scene, "gauss-seidel", tolerance=1e-7)
    b = sol.radiosity[:, 1]
    expected = e / (1 - rho)
    assert np.abs(b / expected - 1).max() < 0.005, (b.min(), b.max())
    area = sol.patches.area_m2
    assert (area * b).sum() / area.sum() == pytest.approx(expected, rel=0.002)
    # The floor's patches (y = 0) carry its material's index.
    mat = sol.patches.material
    floor = scene.materials.index("floor")
    assert np.all((sol.patches.centroids_m[:, 1] < 1e-9) == (mat == floor))
    # Closed: nothing escapes but the form factors' row-sum shortfall (about 10⁻⁵ here).
    assert sol.energy_lm["escaped"] < 1e-4 * sol.energy_lm["emitted"]


def test_one_material_for_every_face():
    v, f = closed_box()
    scene = lightwell.from_arrays(v, f, {"white": {"diffuse": 0.7, "emission_lm_m2": 10}})
    assert scene.materials == ["white"]
    assert lightwell.mesh(scene, max_edge_m=0.5).stats["area_m2"] == pytest.approx(scene.input_area_m2, rel=1e-12)


def test_a_dict_scene_with_a_file(data):
    doc = json.loads((data / "cornell-box" / "scene.json").read_text())
    scene = lightwell.from_dict(doc, base_dir=data / "cornell-box", name="cornell.json")
    loaded = lightwell.load(data / "cornell-box" / "scene.json")
    assert scene.triangles == loaded.triangles and scene.materials == loaded.materials
    a = lightwell.solve(scene)
    b = lightwell.solve(loaded)
    np.testing.assert_array_equal(a.radiosity, b.radiosity)


def test_input_error_names_file_and_place(tmp_path):
    bad = tmp_path / "bad.json"
    bad.write_text('{"geometry": [{"file": "x.obj"}],\n "materials": {"wall": {"diffuse": 1.5}}}')
    with pytest.raises(lightwell.InputError) as e:
        lightwell.load(bad)
    assert e.value.file == str(bad)
    assert e.value.where == "/geometry/0/file"
    assert "cannot open geometry file" in e.value.reason
    assert str(bad) in str(e.value)
    assert isinstance(e.value, ValueError)

    syntax = tmp_path / "syntax.json"
    syntax.write_text('{\n  "name": "x",\n  "geometry": [,]\n}')
    with pytest.raises(lightwell.InputError) as e:
        lightwell.load(syntax)
    assert e.value.file == str(syntax) and e.value.where.startswith("line 3")


def test_input_error_from_arrays():
    v, f = closed_box()
    with pytest.raises(lightwell.InputError) as e:
        lightwell.from_arrays(v, f, {"wall": {"diffuse": 1.5}}, name="doc")
    assert e.value.file == "./doc" and e.value.where == "/materials/wall/diffuse"
    bad = f.copy()
    bad[3, 1] = 99
    with pytest.raises(lightwell.InputError) as e:
        lightwell.from_arrays(v, bad, {"wall": {"diffuse": 0.5}})
    assert e.value.where == "/geometry/0/mesh" and "face 3 names vertex 99 of 8" in e.value.reason
    nan = v.copy()
    nan[2, 0] = np.nan
    with pytest.raises(lightwell.InputError, match="vertex 2 is not finite"):
        lightwell.from_arrays(nan, f, {"wall": {"diffuse": 0.5}})
    with pytest.raises(lightwell.InputError, match="material 2 of 1"):
        lightwell.from_arrays(v, f, {"wall": {"diffuse": 0.5}}, np.full(len(f), 2))
    with pytest.raises(ValueError, match="N×3"):
        lightwell.from_arrays(v[:, :2], f, {"wall": {"diffuse": 0.5}})


def test_input_error_pickles():
    import pickle
    e = lightwell.InputError("f.json: /a: bad", "f.json", "/a", "bad")
    r = pickle.loads(pickle.dumps(e))
    assert (r.file, r.where, r.reason, str(r)) == ("f.json", "/a", "bad", "f.json: /a: bad")
