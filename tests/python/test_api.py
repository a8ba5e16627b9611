"""The package's Python side: the GIL, progress callbacks, batches and the version."""

import os
import threading
import time

import numpy as np
import pytest

import lightwell


def test_version(cli):
    """One version, CMake's project(): the module's and the executable's."""
    assert lightwell.__version__.count(".") == 2
    assert lightwell.__version__ in cli("--version").stdout


def test_solve_releases_the_gil(data):
    """A Python thread keeps running while the solve works in C++."""
    scene = lightwell.load(data / "office" / "scene.json")
    ticks = []
    stop = threading.Event()

    def tick():
        while not stop.is_set():
            ticks.append(time.perf_counter())
            time.sleep(0.005)

    t = threading.Thread(target=tick)
    t.start()
    t0 = time.perf_counter()
    sol = lightwell.solve(scene, max_edge_m=0.5)
    t1 = time.perf_counter()
    stop.set()
    t.join()
    during = [x for x in ticks if t0 < x < t1]
    # Held GIL: no tick at all during the call. Released: about one per 5 ms (at least a
    # quarter of that on a busy machine).
    assert len(during) > 0.25 * (t1 - t0) / 0.005, (len(during), t1 - t0)
    assert sol.grids["work_plane"].Eavg_lx > 0


def test_thread_limit(data):
    """set_threads is the command line's --threads: the same numbers on one thread."""
    scene = lightwell.load(data / "cornell-box" / "scene.json")
    every = lightwell.solve(scene, "gauss-seidel", max_edge_m=0.2)
    try:
        lightwell.set_threads(1)
        assert lightwell.threads() == 1
        one = lightwell.solve(scene, "gauss-seidel", max_edge_m=0.2)
    finally:
        lightwell.set_threads(None)
    assert lightwell.threads() == len(os.sched_getaffinity(0))  # TBB's default: the cores this process may use
    np.testing.assert_array_equal(one.radiosity, every.radiosity)
    assert one.report_json() == every.report_json()
    with pytest.raises(ValueError):
        lightwell.set_threads(-2)


def test_progress_callback(data):
    calls = []
    lightwell.solve(data / "cornell-box" / "scene.json", progress=lambda *a: calls.append(a))
    stages = [c[0] for c in calls if c[3]]
    assert "meshing" in stages and len(stages) >= 2, stages
    for stage, fraction, elapsed, done in calls:
        assert 0 <= fraction <= 1 and elapsed >= 0
        if done:
            assert fraction == 1


def test_progress_errors_are_raised(data):
    def broken(stage, fraction, elapsed, done):
        raise KeyError("from the callback")

    with pytest.raises(KeyError, match="from the callback"):
        lightwell.solve(data / "cornell-box" / "scene.json", progress=broken)
    # …and the next call runs without it.
    assert lightwell.solve(data / "cornell-box" / "scene.json").converged


def test_progress_line_without_tqdm(data, capsys, monkeypatch):
    import builtins
    real_import = builtins.__import__

    def no_tqdm(name, *args, **kwargs):
        if name.startswith("tqdm"):
            raise ImportError(name)
        return real_import(name, *args, **kwargs)

    monkeypatch.setattr(builtins, "__import__", no_tqdm)
    lightwell.mesh(data / "cornell-box" / "scene.json", progress=True)
    assert "meshing" in capsys.readouterr().err


def test_progress_bars_with_tqdm(data, monkeypatch):
    """progress=True: one tqdm bar per stage, closed at 100 %."""
    import sys
    import types

    bars = []

    class FakeTqdm:
        def __init__(self, total, desc, **kwargs):
            self.total, self.desc, self.n, self.closed = total, desc, 0, False
            bars.append(self)

        def refresh(self):
            assert 0 <= self.n <= self.total

        def close(self):
            self.closed = True

    module = types.ModuleType("tqdm.auto")
    module.tqdm = FakeTqdm
    monkeypatch.setitem(sys.modules, "tqdm", types.ModuleType("tqdm"))
    monkeypatch.setitem(sys.modules, "tqdm.auto", module)
    lightwell.solve(data / "cornell-box" / "scene.json", progress=True)
    stages = [b.desc for b in bars]
    assert stages[0] == "meshing" and len(stages) >= 3, stages
    assert all(b.closed and b.n == 100 for b in bars), [(b.desc, b.n, b.closed) for b in bars]


def test_batch(data, tmp_path):
    cornell = data / "cornell-box" / "scene.json"
    rows = lightwell.batch(
        [cornell, {"name": "dark-white", "scene": cornell, "overrides": {"materials": {"white": {"diffuse": 0.1}}}}],
        tmp_path / "out", jobs=2, dataframe=False)
    assert [(r["scene"], r["grid"]) for r in rows] == [("cornell-box", "floor"), ("dark-white", "floor")]
    assert rows[0]["scene_file"] == str(cornell)
    assert all(r["status"] == "ok" for r in rows), rows
    by_name = {r["scene"]: r for r in rows}
    assert by_name["dark-white"]["E_avg_lx"] != pytest.approx(rows[0]["E_avg_lx"], rel=1e-3)
    # The figures are those of each scene's report.json.
    import json
    first = rows[0]
    report = json.loads((tmp_path / "out" / first["scene"] / "report.json").read_text())
    assert report["grids"][0]["E_avg_lx"] == first["E_avg_lx"]
    # A second run finds them up to date.
    again = lightwell.batch([cornell], tmp_path / "out", dataframe=False)
    assert again[0]["status"] == "skipped"


def test_batch_failure_is_a_row(tmp_path):
    bad = tmp_path / "bad.json"
    bad.write_text('{"geometry": [{"file": "missing.obj"}]}')
    rows = lightwell.batch([bad], dataframe=False)
    assert rows[0]["status"] == "failed" and "missing.obj" in rows[0]["error"]


def test_batch_bad_arguments(tmp_path):
    missing = tmp_path / "nothing-here.json"
    with pytest.raises(lightwell.InputError) as e:
        lightwell.batch([missing])
    assert e.value.file == str(missing) and e.value.reason == "no such file or folder"
    manifest = tmp_path / "manifest.json"
    manifest.write_text('{"scenes": [{"scene": "a.json", "colour": 1}]}')
    with pytest.raises(lightwell.InputError) as e:
        lightwell.batch([manifest])
    assert e.value.file == str(manifest) and e.value.where.startswith("/scenes/0"), (e.value.file, e.value.where)


def test_batch_dataframe(data, tmp_path):
    pd = pytest.importorskip("pandas")
    df = lightwell.batch([data / "cornell-box" / "scene.json"], tmp_path / "o")
    assert isinstance(df, pd.DataFrame) and list(df["status"]) == ["ok"]
