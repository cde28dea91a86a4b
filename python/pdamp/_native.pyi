# Type stubs of the native module (python/src/lib.rs). The public API is pdamp/__init__.py;
# these functions take its checked arguments and return (summary text, JSON text, table text).
from typing import Callable, List, Optional, Tuple

import numpy as np
import numpy.typing as npt

_Report = Tuple[str, str, str]
_Array = npt.NDArray[np.float64]

def spectrum(x: _Array, name: str, dt: float, window: str, freq: Optional[float], min_peak: float) -> _Report: ...
def poincare(t: _Array, z: _Array, v: Optional[_Array], name: str, freq: float, t0: float, tol: float) -> _Report: ...
def embed(x: _Array, name: str, dim: int, delay: int) -> _Report: ...
def correlation(x: _Array, name: str, dim: int, delay: int, theiler: int, octaves: int) -> _Report: ...
def mutual(x: _Array, name: str, bins: int, max_delay: int) -> _Report: ...
def fnn(x: _Array, name: str, dim: int, max_dim: int, delay: int, ratio: float, theiler: int, dim_ratio: float, threshold: float, kennel: bool, threads: Optional[int] = None) -> _Report: ...
def lyapunov(x: _Array, name: str, dim: int, max_dim: int, delay: int, eps_min: Optional[float], eps_max: Optional[float], eps_count: int, steps: int, theiler: int, reference: Optional[int], dt: Optional[float], threads: Optional[int] = None) -> _Report: ...
def frf_fit(f: _Array, x: _Array, stiffness: float, base_amplitude: float, damping: float, weighting: str) -> _Report: ...
def amplitude(t: _Array, x: _Array, name: str, freq: float) -> _Report: ...
def scene_toml(text: str) -> str: ...
def scene_with(text: str, overrides_json: str) -> str: ...
def scene_json(text: str) -> str: ...
def paper_scene() -> str: ...
def default_cache() -> str: ...
def read_columns(path: str) -> Tuple[List[str], List[_Array]]: ...
def run(
    scene_text: str,
    out: str,
    cache: str,
    freq: Optional[float] = None,
    duration: Optional[float] = None,
    dt: Optional[float] = None,
    engine: Optional[str] = None,
    force: bool = False,
    record_only: bool = False,
    checkpoint_every: Optional[float] = None,
    snapshots: Optional[float] = None,
    progress: Optional[Callable[[str, float, float], None]] = None,
) -> str: ...
def sweep(
    scene_text: str,
    freqs: str,
    out: str,
    cache: str,
    duration: Optional[float] = None,
    transient: Optional[float] = None,
    dt: Optional[float] = None,
    engine: Optional[str] = None,
    jobs: Optional[int] = None,
    model: str = "dem",
    record_only: bool = False,
    start: str = "lumped",
    checkpoint_every: Optional[float] = None,
    force: bool = False,
    progress: Optional[Callable[[str, float, float], None]] = None,
) -> str: ...
def estimate(
    scene_text: str,
    freqs: str,
    cache: str,
    duration: Optional[float] = None,
    transient: Optional[float] = None,
    dt: Optional[float] = None,
    engine: Optional[str] = None,
    jobs: Optional[int] = None,
    force: bool = False,
    progress: Optional[Callable[[str, float, float], None]] = None,
) -> str: ...
def analyse(dir: str, transient: Optional[float] = None) -> str: ...
def version() -> str: ...
def generate(system: str, n: int, dt: float) -> Tuple[_Array, float]: ...
