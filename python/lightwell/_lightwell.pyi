# Type stubs of lightwell._lightwell, the C++ module under the lightwell package. Units: m,
# lm/m², lx, cd/m², lm; colour is linear Rec.709 RGB. Arrays marked "view" are read-only
# views of the C++ data, kept alive by the object they came from.
from typing import Any, Callable, Optional

import numpy as np
import numpy.typing as npt

__version__: str
ray_engine_version: str

_Progress = Optional[Callable[[str, float, float, bool], Any]]
_F64 = npt.NDArray[np.float64]
_I32 = npt.NDArray[np.int32]
_F32 = npt.NDArray[np.float32]

class Scene:
    name: str
    source: str
    up: list[float]
    materials: list[str]
    surfaces: list[str]
    grids: list[str]
    views: list[str]
    lights: list[str]
    triangles: int
    input_area_m2: float  # m²
    dropped_degenerate: int
    warnings: list[str]
    max_edge_m: float  # m
    has_sky: bool

class Patches:
    def __len__(self) -> int: ...
    faces: _I32  # F×3 vertex indices (view)
    normals: _F64  # F×3 unit normals (view)
    centroids_m: _F64  # F×3, m (view)
    area_m2: _F64  # F, m² (view)
    material: _I32  # F, indices into Scene.materials (view)
    surface: _I32  # F, indices into Scene.surfaces (view)
    region: _I32  # F, planar regions (view)
    vertices_m: _F64  # V×3, m (view)
    stats: dict[str, Any]
    warnings: list[str]

class Grid:
    name: str
    def __len__(self) -> int: ...
    points_m: _F64  # N×3, m (view)
    normals: _F64  # N×3 (view)
    E_direct_lx: _F64  # N, lx (view)
    E_indirect_lx: _F64  # N, lx (view)
    E_lx: _F64  # N, lx (new array)
    Eavg_lx: float
    Emin_lx: float
    Emax_lx: float
    U0: float  # Emin / Eavg
    cell_area_m2: float  # m² per point; 0 for a point list
    def csv(self) -> str: ...

class Solution:
    scene: Scene
    radiosity: _F64  # N×3, lm/m² (view)
    emission: _F64  # N×3, lm/m² (view)
    illuminance_rgb_lx: _F64  # N×3, lx (view)
    illuminance_lx: _F64  # N, lx (Y; new array)
    luminance_cd_m2: _F64  # N, cd/m² (Y/π; new array)
    vertex_radiosity: _F64  # V×3, lm/m² (view)
    patches: Patches
    grids: dict[str, Grid]
    method: str
    iterations: int
    residual: float
    converged: bool
    rays: int
    energy_lm: dict[str, float]
    warnings: list[str]
    stages_s: dict[str, float]
    seconds: float
    def report_json(self) -> str: ...
    def write(self, outdir: str) -> None: ...

class RenderSettings:
    width: int
    height: int
    spp: int
    adaptive: bool
    adaptive_threshold: float
    adaptive_depth: int
    max_depth: int
    illuminance: bool
    final_gather: bool
    seed: int
    def __init__(self) -> None: ...

def load(path: str) -> Scene: ...
def parse_scene(text: str, path: str, meshes: list[dict[str, Any]] = ...) -> Scene: ...
def mesh(scene: Scene, max_edge_m: Optional[float] = ..., progress: _Progress = ...) -> Patches: ...
def solve(scene: Scene, method: Optional[str] = ..., tolerance: Optional[float] = ..., rays: Optional[int] = ...,
          seed: Optional[int] = ..., memory_budget_gib: Optional[float] = ..., link_tolerance: Optional[float] = ...,
          max_edge_m: Optional[float] = ..., ambient: bool = ..., progress: _Progress = ...) -> Solution: ...
def render_solution(solution: Solution, view: Optional[str], settings: RenderSettings) -> tuple[_F32, Optional[_F32], dict[str, Any]]: ...
def plot_solved(outdir: str, grid: str, out: str, width_px: int, levels_lx: list[float]) -> list[str]: ...
def render_solved(path: str, view: Optional[str], settings: RenderSettings) -> tuple[_F32, Optional[_F32], dict[str, Any]]: ...
def set_threads(threads: Optional[int]) -> None: ...
def threads() -> int: ...
def write_image(path: str, pixels: _F32, attributes: dict[str, str], ev100: Optional[float] = ...) -> float: ...
def read_image(path: str) -> tuple[_F32, dict[str, str]]: ...
