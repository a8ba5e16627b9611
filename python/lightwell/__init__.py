"""lightwell: radiosity-first architectural lighting, from Python.

The pipeline of the ``lightwell`` command line, with numpy arrays in and out (docs/python.md)::

    import lightwell
    scene = lightwell.load("data/office/scene.json")
    sol = lightwell.solve(scene)
    wp = sol.grids["work_plane"]
    print(wp.Eavg_lx, wp.U0)           # lx, Emin/Eavg
    sol.write("out/office")            # exactly what `lightwell solve` writes
    img = lightwell.render(sol, view="desk", spp=16)   # H×W×3 float32, cd/m²
    img.save("desk.exr")

Units are lightwell's everywhere: lengths in m, radiosity and exitance in lm/m², illuminance
in lx, luminance in cd/m², flux in lm. Colour is linear Rec.709 RGB; photometric values are
Y = 0.2126 R + 0.7152 G + 0.0722 B. Bad input raises :class:`InputError`, which names the file,
the place in it and what is wrong. Meshing, solving and rendering release the GIL.
"""

from __future__ import annotations

import atexit
import json
import math
import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path
from typing import Any, Callable, Iterable, Mapping, Optional, Sequence, Union

import numpy as np

from . import _lightwell
from ._errors import InputError
from ._lightwell import Grid, Patches, RenderSettings, Scene, Solution

__version__: str = _lightwell.__version__
set_threads = _lightwell.set_threads
threads = _lightwell.threads
atexit.register(set_threads, None)  # the limit goes before TBB does
__all__ = [
    "InputError", "Scene", "Patches", "Solution", "Grid", "Image",
    "load", "from_dict", "from_arrays", "mesh", "solve", "render", "read_image", "plot", "batch", "executable",
    "set_threads", "threads",
]

PathLike = Union[str, "os.PathLike[str]"]
# progress: None (nothing), True (tqdm when installed, else a line on standard error), or a
# callable(stage: str, fraction: float, elapsed_s: float, done: bool).
ProgressArg = Union[None, bool, Callable[[str, float, float, bool], Any]]


# ---- progress ------------------------------------------------------------------------------

class _TqdmProgress:
    """One tqdm bar per stage, 0 to 100 %."""

    def __init__(self, tqdm_cls) -> None:
        self._tqdm = tqdm_cls
        self._bar = None
        self._stage = None

    def __call__(self, stage: str, fraction: float, elapsed_s: float, done: bool) -> None:
        if stage != self._stage:
            self.close()
            self._stage = stage
            self._bar = self._tqdm(total=100, desc=stage, unit="%", leave=True,
                                   bar_format="{desc:<22} {percentage:5.1f}% |{bar}| [{elapsed}<{remaining}]")
        self._bar.n = round(100 * fraction, 1)
        self._bar.refresh()
        if done:
            self.close()

    def close(self) -> None:
        if self._bar is not None:
            self._bar.close()
        self._bar = None
        self._stage = None


def _line_progress(stage: str, fraction: float, elapsed_s: float, done: bool) -> None:
    """The command line's progress line, on standard error."""
    if done:
        eta = f"done in {elapsed_s:.1f} s"
    elif fraction > 0.01:
        eta = f"ETA {elapsed_s * (1 - fraction) / fraction:.0f} s"
    else:
        eta = "--"
    sys.stderr.write(f"\r\033[K{stage:<22} {100 * fraction:5.1f}%  {eta}" + ("\n" if done else ""))
    sys.stderr.flush()


def _progress(progress: ProgressArg):
    if progress is None or progress is False:
        return None
    if progress is True:
        try:
            from tqdm.auto import tqdm
        except ImportError:
            return _line_progress
        return _TqdmProgress(tqdm)
    if not callable(progress):
        raise TypeError("progress must be None, True or a callable(stage, fraction, elapsed_s, done)")
    return progress


def _warn(messages: Iterable[str]) -> None:
    import warnings
    for m in messages:
        warnings.warn(m, RuntimeWarning, stacklevel=3)


# ---- scenes --------------------------------------------------------------------------------

def load(path: PathLike) -> Scene:
    """Reads a scene file (.json), or a model file as a scene (.obj with its MTL, .hbjson,
    .gltf/.glb, .fbx, .dae, .3ds, .stl, .dxf). Raises InputError."""
    scene = _lightwell.load(os.fspath(path))
    _warn(scene.warnings)
    return scene


def _jsonable(value: Any) -> Any:
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, Mapping):
        return {str(k): _jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_jsonable(v) for v in value]
    return value


def from_dict(document: Mapping[str, Any], base_dir: PathLike = ".", name: str = "<dict>",
              meshes: Sequence[Mapping[str, Any]] = ()) -> Scene:
    """A scene from a dict shaped like a scene file (docs/scene-format.md).

    Relative paths in it (geometry files, photometry) start from ``base_dir``; ``name`` is the
    document's name in messages. A geometry entry ``{"mesh": i, ...}`` takes the i-th of
    ``meshes``: dicts with ``vertices_m`` (N×3, m), ``faces`` (M×3 vertex indices,
    counter-clockwise seen from the front) and, optionally, ``face_material`` (M indices into
    ``material_names``). Raises InputError."""
    text = json.dumps(_jsonable(document), allow_nan=True)
    scene = _lightwell.parse_scene(text, os.path.join(os.fspath(base_dir), name), list(meshes))
    _warn(scene.warnings)
    return scene


def from_arrays(vertices_m, faces, materials: Mapping[str, Mapping[str, Any]], face_material=None, *,
                material_names: Optional[Sequence[str]] = None, name: str = "arrays", up: str = "y",
                **scene_fields: Any) -> Scene:
    """A scene from numpy arrays.

    - ``vertices_m``: N×3 float positions (m); ``faces``: M×3 vertex indices, counter-clockwise
      seen from the side that emits and receives.
    - ``materials``: name → fields as a scene file's "materials" holds them (``diffuse``,
      ``emission_lm_m2``, ``emission_flux_lm``, ``specular``, ``transmittance``, ...).
    - ``face_material``: M indices into ``material_names`` (default: the materials' names in
      order), or one material's name for every face; None: the only material.
    - ``scene_fields``: the scene file's other fields (``lights``, ``grids``, ``views``,
      ``sky``, ``meshing``, ``solver``).
    """
    names = list(material_names) if material_names is not None else list(materials)
    entry: dict[str, Any] = {"mesh": 0}
    mesh: dict[str, Any] = {"vertices_m": np.asarray(vertices_m, dtype=np.float64),
                            "faces": np.asarray(faces, dtype=np.int64)}
    if face_material is None or isinstance(face_material, str):
        if face_material is None and len(names) != 1:
            raise ValueError("give face_material: the scene has more than one material")
        entry["material"] = face_material if isinstance(face_material, str) else names[0]
    else:
        mesh["face_material"] = np.asarray(face_material, dtype=np.int64)
        mesh["material_names"] = names
    doc = {"name": name, "up": up, "geometry": [entry], "materials": dict(materials), **scene_fields}
    return from_dict(doc, name=name, meshes=[mesh])


def _scene(scene: Union[Scene, PathLike, Mapping[str, Any]]) -> Scene:
    if isinstance(scene, Scene):
        return scene
    if isinstance(scene, Mapping):
        return from_dict(scene)
    return load(scene)


# ---- meshing and solving -------------------------------------------------------------------

def mesh(scene: Union[Scene, PathLike, Mapping[str, Any]], max_edge_m: Optional[float] = None,
         progress: ProgressArg = None) -> Patches:
    """Subdivides the scene's surfaces into patches of at most ``max_edge_m`` (m; default: the
    scene's), as ``lightwell mesh`` does."""
    p = _lightwell.mesh(_scene(scene), max_edge_m, _progress(progress))
    _warn(p.warnings)
    return p


def solve(scene: Union[Scene, PathLike, Mapping[str, Any]], method: Optional[str] = None, *,
          tolerance: Optional[float] = None, rays: Optional[int] = None, seed: Optional[int] = None,
          memory_budget_gib: Optional[float] = None, link_tolerance: Optional[float] = None,
          max_edge_m: Optional[float] = None, ambient: bool = False, progress: ProgressArg = None) -> Solution:
    """Meshes and solves the scene's radiosity and measures its grids, as ``lightwell solve``
    does with the same options: the same settings give the same numbers, bit for bit.

    - ``method``: "auto" (hierarchical past 1000 patches, else Gauss-Seidel), "hierarchical",
      "gauss-seidel", "jacobi", "progressive", "direct"; default: the scene's.
    - ``tolerance``: relative residual (gathering) or unshot flux fraction (progressive).
    - ``rays``: visibility rays per patch pair; ``seed``: the sampling seed.
    - ``memory_budget_gib``: the dense matrix's or the links' budget (GiB).
    - ``link_tolerance``: hierarchical τ; ``max_edge_m``: the patches' edge (m).
    """
    sol = _lightwell.solve(_scene(scene), method, tolerance, rays, seed, memory_budget_gib, link_tolerance,
                           max_edge_m, ambient, _progress(progress))
    _warn(sol.warnings)
    return sol


# ---- images --------------------------------------------------------------------------------

class Image(np.ndarray):
    """A rendered image: an H×W×3 float32 array of linear Rec.709 radiance (cd/m² per channel).

    ``info`` says what made it (scene, view, mode, samples, seconds); ``illuminance_lx`` is
    the H×W illuminance at the first diffuse hit (lx) when the render asked for it."""

    info: dict
    illuminance_lx: Optional[np.ndarray]

    def __new__(cls, pixels: np.ndarray, info: Optional[dict] = None, illuminance_lx: Optional[np.ndarray] = None):
        obj = np.asarray(pixels, dtype=np.float32).view(cls)
        obj.info = dict(info or {})
        obj.illuminance_lx = illuminance_lx
        return obj

    def __array_finalize__(self, obj) -> None:
        self.info = getattr(obj, "info", {})
        self.illuminance_lx = getattr(obj, "illuminance_lx", None)

    @property
    def luminance_cd_m2(self) -> np.ndarray:
        """H×W photometric luminance Y (cd/m²)."""
        a = np.asarray(self, dtype=np.float64)
        return 0.2126 * a[..., 0] + 0.7152 * a[..., 1] + 0.0722 * a[..., 2]

    def save(self, path: PathLike, exposure: Union[str, float] = "auto") -> float:
        """Writes the image: ``.exr`` keeps the linear radiance (cd/m²; with the illuminance as
        a fourth channel E_lx when the render has it); ``.png``, ``.jpg``, ``.tif`` are sRGB
        at ``exposure`` EV100 ("auto": from the log-average luminance). Atomic. Returns the
        EV100 used (0 for EXR)."""
        path = os.fspath(path)
        attrs = {f"lightwell:{k}": str(v) for k, v in self.info.items() if k in ("scene", "view", "mode", "spp")}
        pixels = np.ascontiguousarray(self, dtype=np.float32)
        if path.lower().endswith(".exr"):
            attrs["lightwell:units"] = "cd/m2 per channel: linear Rec.709 radiance (Y = 0.2126 R + 0.7152 G + 0.0722 B)"
            if self.illuminance_lx is not None:
                pixels = np.concatenate([pixels, np.asarray(self.illuminance_lx, np.float32)[..., None]], axis=2)
                attrs["lightwell:E_lx"] = "illuminance at the first diffuse hit (lx)"
            return _lightwell.write_image(path, pixels, attrs, None)
        ev = None if exposure == "auto" else float(exposure)
        return _lightwell.write_image(path, pixels, attrs, ev)


def read_image(path: PathLike) -> Image:
    """Reads an image file (EXR: the radiance, cd/m²) as an Image; its attributes go to ``info``."""
    pixels, attrs = _lightwell.read_image(os.fspath(path))
    info = {k.split(":", 1)[-1]: v for k, v in attrs.items()}
    if pixels.shape[2] == 4:
        return Image(pixels[..., :3], info, np.ascontiguousarray(pixels[..., 3]))
    return Image(pixels, info)


def render(source: Union[Solution, PathLike], view: Optional[str] = None, *, spp: Optional[int] = None,
           size: Optional[tuple[int, int]] = None, final_gather: bool = False, max_depth: int = 5,
           adaptive: bool = False, adaptive_threshold: float = 0.1, adaptive_depth: int = 3,
           illuminance: bool = False, seed: int = 1) -> Image:
    """The final ray-traced picture of a view, as ``lightwell render`` draws it.

    ``source``: a Solution, a solved folder (its solution.lwb and report.json) or a .lwb file.
    ``view``: the view's name (default: the scene's first); ``spp``: samples per pixel
    (default: the view's); ``size``: (width, height) in pixels (default: the view's).
    ``final_gather``: direct light recomputed per sample; else the baked vertex radiosities.
    ``illuminance``: also the illuminance at the first diffuse hit (``Image.illuminance_lx``)."""
    rs = RenderSettings()
    if spp is not None:
        if spp < 1:
            raise ValueError("spp must be at least 1")
        rs.spp = int(spp)
    if size is not None:
        rs.width, rs.height = (int(v) for v in size)
        if rs.width < 1 or rs.height < 1:
            raise ValueError("size must be (width, height), in pixels, at least 1 each")
    if max_depth < 1:
        raise ValueError("max_depth must be at least 1")
    rs.max_depth = int(max_depth)
    rs.final_gather = bool(final_gather)
    rs.adaptive, rs.adaptive_threshold, rs.adaptive_depth = bool(adaptive), float(adaptive_threshold), int(adaptive_depth)
    rs.illuminance = bool(illuminance)
    rs.seed = int(seed)
    if isinstance(source, Solution):
        pixels, lux, info = _lightwell.render_solution(source, view, rs)
    else:
        pixels, lux, info = _lightwell.render_solved(os.fspath(source), view, rs)
    return Image(pixels, info, None if lux is None else lux[..., 0])


def plot(folder: PathLike, grid: Optional[str] = None, output: Optional[PathLike] = None, *, width: int = 1400,
         levels_lx: Optional[Sequence[float]] = None) -> list[str]:
    """Isolux plans of a solved folder's grids, as ``lightwell plot`` draws them (docs/plans.md).

    ``grid``: one grid's name (default: every grid). ``output``: a ``.png`` or ``.svg`` file for
    one grid, or a folder for ``NAME.plan.png`` and ``.svg`` of each (default: the folder's
    ``grids/``). ``width``: pixels (400 to 8000). ``levels_lx``: the isolux values (default:
    round values over the grid's range). Returns the files written. A Solution is plotted
    after ``Solution.write(folder)``."""
    if not 400 <= int(width) <= 8000:
        raise ValueError("width must be 400 to 8000 pixels")
    levels = [float(v) for v in (levels_lx or [])]
    if any(not (v > 0 and math.isfinite(v)) for v in levels):
        raise ValueError("levels_lx must be positive, finite illuminances (lx)")
    return list(_lightwell.plot_solved(os.fspath(folder), grid or "", os.fspath(output) if output else "", int(width),
                                       levels))


# ---- batches -------------------------------------------------------------------------------

def executable() -> str:
    """The ``lightwell`` executable that batches run: $LIGHTWELL_EXECUTABLE, the one installed
    with this package (the environment's scripts, or lightwell/bin), or the first on PATH."""
    import sysconfig
    env = os.environ.get("LIGHTWELL_EXECUTABLE")
    if env:
        return env
    for candidate in (Path(sysconfig.get_path("scripts")) / "lightwell", Path(__file__).with_name("bin") / "lightwell"):
        if candidate.exists():
            return str(candidate)
    found = shutil.which("lightwell")
    if found:
        return found
    raise FileNotFoundError("no lightwell executable: set LIGHTWELL_EXECUTABLE or put lightwell on PATH")


def batch(scenes: Sequence[Union[PathLike, Mapping[str, Any]]], output: Optional[PathLike] = None, *, jobs: int = 1,
          threads_per_job: Optional[int] = None, force: bool = False, render: bool = False,
          memory_limit_gib: Optional[float] = None, timeout_s: Optional[float] = None, daylight: bool = False,
          sky: Optional[str] = None, sky_lx: Optional[float] = None, epw: Optional[PathLike] = None,
          blinds: Optional[float] = None, dataframe: Optional[bool] = None):
    """Solves many scenes as ``lightwell batch`` does, each in its own process, ``jobs`` at once.

    ``scenes``: scene files, folders and manifests, or manifest entries as dicts (``{"scene":
    path, "name": ..., "overrides": {...}, "render": [...]}``, docs/batch.md), solved after the
    paths. ``output``: the output root (default: a temporary folder, removed after reading the
    summary).

    Returns the summary, one row per scene and grid as summary.csv has them: a pandas DataFrame
    when pandas is installed (``dataframe=None`` or True), else a list of dicts. A failed scene is a
    row with status "failed" and its error; it raises nothing. Bad arguments or a broken
    manifest raise InputError."""
    temp = tempfile.mkdtemp(prefix="lightwell-batch-")  # the manifest of dict entries; the output by default
    if output is None:
        output = os.path.join(temp, "out")
    try:
        args: list[str] = []
        entries = []
        for s in scenes:
            if isinstance(s, Mapping):
                if "scene" not in s:
                    raise ValueError(f"a manifest entry needs a \"scene\": {dict(s)!r}")
                entries.append(dict(s, scene=os.path.abspath(os.fspath(s["scene"]))))
            else:
                args.append(os.fspath(s))
        if entries:
            manifest = os.path.join(temp, "manifest.json")
            with open(manifest, "w") as f:
                json.dump({"scenes": _jsonable(entries)}, f)
            args.append(manifest)
        cmd = [executable(), "--quiet", "batch", *args, "-o", os.fspath(output), "--jobs", str(int(jobs))]
        if threads_per_job:
            cmd += ["--threads-per-job", str(int(threads_per_job))]
        for flag, on in (("--force", force), ("--render", render), ("--daylight", daylight)):
            if on:
                cmd.append(flag)
        for opt, value in (("--memory-limit", memory_limit_gib), ("--timeout", timeout_s), ("--sky", sky),
                           ("--sky-lx", sky_lx), ("--epw", epw), ("--blinds", blinds)):
            if value is not None:
                cmd += [opt, os.fspath(value) if isinstance(value, os.PathLike) else str(value)]
        run = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        summary_file = Path(output, "summary.json")
        # 1: some scene failed, and the summary says why; anything else is the batch's own error.
        if run.returncode not in (0, 1) or not summary_file.exists():
            _raise_batch_error(run.stderr, run.returncode)
        summary = json.loads(summary_file.read_text())
    finally:
        shutil.rmtree(temp, ignore_errors=True)
    rows = _summary_rows(summary)
    if dataframe is not False:
        try:
            import pandas as pd
        except ImportError:
            if dataframe:
                raise
        else:
            return pd.DataFrame(rows)
    return rows


def _raise_batch_error(stderr: str, code: int) -> None:
    # The command line's error line: "lightwell: error: FILE: WHERE: REASON" (WHERE may be absent).
    prefix = "lightwell: error: "
    line = next((ln for ln in stderr.splitlines() if ln.startswith(prefix)), "")
    message = line[len(prefix):] if line else f"lightwell batch exited {code}: {stderr.strip()}"
    if code == 2 and line:
        parts = message.split(": ", 2)
        file, where, reason = (parts[0], "", parts[1]) if len(parts) == 2 else (parts + ["", ""])[:3]
        raise InputError(message, file, where, reason)
    raise RuntimeError(message)


def _summary_rows(summary: Mapping[str, Any]) -> list[dict]:
    """summary.json's scenes, one row per scene and grid (summary.csv's rows)."""
    rows = []
    for scene in summary.get("scenes", []):
        # summary.csv's first columns: the job's name as "scene", the grid, the status.
        base = {"scene": scene.get("name"), "grid": None, "status": scene.get("status")}
        base.update({k: v for k, v in scene.items() if k not in ("name", "scene", "status", "grids")})
        base["scene_file"] = scene.get("scene")
        grids = scene.get("grids") or []
        if not grids:
            rows.append(base)
        for g in grids:
            row = dict(base)
            row.update({("grid" if k == "name" else k): v for k, v in g.items()})
            rows.append(row)
    return rows
