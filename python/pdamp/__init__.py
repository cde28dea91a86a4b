"""pdamp from Python: the particle damper's DEM runs and the nonlinear-dynamics analysis of
their motion, numpy in and numpy out, with the same numbers as the ``pdamp`` command line.

Three calls::

    import numpy as np, pdamp
    r = pdamp.run(pdamp.Scene(), freq=13.0, duration=0.5, engine="fast")
    z = r.series["z_com"]                       # numpy float64 array
    pdamp.mutual(z[len(z) // 3:]).result["first_minimum"]

Each analysis function takes contiguous 1-D float64 arrays (lists are converted; anything
else is a TypeError or ValueError naming the argument), uses TISEAN's defaults under the
command line's option names, and returns a :class:`Report`. Errors are the classes of
:mod:`pdamp._errors`, each also the built-in exception of its kind.
"""

from __future__ import annotations

import json
import os
import sys
import tempfile
import warnings
from pathlib import Path
from typing import Any, Callable, Dict, Mapping, Optional, Sequence, Union

import numpy as np

from . import _native
from ._errors import (
    AnalysisError,
    FileError,
    Interrupted,
    OptionError,
    PdampError,
    RunError,
    SceneError,
)

__version__: str = _native.version()

__all__ = [
    "AnalysisError",
    "FileError",
    "Interrupted",
    "OptionError",
    "PdampError",
    "Report",
    "Run",
    "RunError",
    "Scene",
    "SceneError",
    "amplitude",
    "correlation",
    "embed",
    "fnn",
    "frf_fit",
    "generate",
    "lyapunov",
    "mutual",
    "poincare",
    "read_columns",
    "regime",
    "run",
    "spectrum",
    "estimate",
    "sweep",
    "Sweep",
]

ArrayLike = Union[np.ndarray, Sequence[float]]


def _array(x: Any) -> Any:
    """Lists and tuples become float64 arrays; arrays pass as they are (checked natively)."""
    if isinstance(x, (list, tuple)):
        return np.asarray(x, dtype=np.float64)
    return x


def _arrays(v: Any) -> Any:
    """JSON lists of numbers (or of equal rows of numbers) as float64 arrays, recursively."""
    if isinstance(v, dict):
        return {k: _arrays(x) for k, x in v.items()}
    if isinstance(v, list) and v:
        number = lambda x: isinstance(x, (int, float)) and not isinstance(x, bool)
        if all(number(x) for x in v):
            return np.asarray(v, dtype=np.float64)
        # JSON has no NaN: pdamp writes a missing value (a slope with too few pairs) as null.
        if any(number(x) for x in v) and all(number(x) or x is None for x in v):
            return np.asarray([np.nan if x is None else x for x in v], dtype=np.float64)
        if all(isinstance(r, list) and r and all(number(x) for x in r) for r in v) and (
            len({len(r) for r in v}) == 1
        ):
            return np.asarray(v, dtype=np.float64)
        return [_arrays(x) for x in v]
    return v


class Report:
    """What one analysis gives, as ``pdamp analyze`` gives it.

    ``result``: the ``--json`` object, its lists of numbers as float64 arrays; ``raw``: the
    same object as parsed from JSON (lists); ``text``: the summary the command line prints;
    ``table``: the curve as ``--csv`` writes it. ``report["key"]`` reads ``result``.
    """

    def __init__(self, text: str, json_text: str, table: str) -> None:
        self.text = text
        self.raw: Dict[str, Any] = json.loads(json_text)
        self.result: Dict[str, Any] = _arrays(self.raw)
        self.table = table

    def __getitem__(self, key: str) -> Any:
        return self.result[key]

    def __repr__(self) -> str:
        return f"Report({self.text.strip()!r})"


def spectrum(
    x: ArrayLike,
    dt: float,
    *,
    freq: Optional[float] = None,
    window: str = "hann",
    min_peak: float = 0.05,
    name: str = "x",
) -> Report:
    """The amplitude spectrum of ``x`` sampled every ``dt`` s, and its peaks above
    ``min_peak`` of the largest, named against the forcing ``freq`` (Hz) when given
    (``pdamp analyze spectrum``). ``window``: "hann" or "rectangular"."""
    return Report(*_native.spectrum(_array(x), name, dt, window, freq, min_peak))


def poincare(
    t: ArrayLike,
    z: ArrayLike,
    freq: float,
    *,
    v: Optional[ArrayLike] = None,
    t0: float = 0.0,
    tol: float = 0.01,
    name: str = "z",
) -> Report:
    """The stroboscopic section of ``z`` (at times ``t``; velocities ``v`` for Hermite
    interpolation) every forcing period 1/``freq`` from ``t0``, and its verdict at tolerance
    ``tol`` (``pdamp analyze poincare``)."""
    vv = None if v is None else _array(v)
    return Report(*_native.poincare(_array(t), _array(z), vv, name, freq, t0, tol))


def embed(x: ArrayLike, *, dim: int = 3, delay: int = 1, name: str = "x") -> Report:
    """The delay embedding of ``x`` in ``dim`` dimensions at ``delay`` samples (TISEAN's
    ``delay -m -d``; ``pdamp analyze embed``)."""
    return Report(*_native.embed(_array(x), name, dim, delay))


def mutual(x: ArrayLike, *, bins: int = 16, max_delay: int = 20, name: str = "x") -> Report:
    """The time-delayed mutual information of ``x`` in ``bins`` boxes up to ``max_delay``
    samples, and its first minimum (TISEAN's ``mutual -b -D``; ``pdamp analyze mutual``)."""
    return Report(*_native.mutual(_array(x), name, bins, max_delay))


def correlation(
    x: ArrayLike,
    *,
    dim: int = 2,
    delay: int = 1,
    theiler: int = 0,
    octaves: int = 8,
    name: str = "x",
) -> Report:
    """The correlation sum of ``x`` in delay space (``dim``, ``delay``; pairs within
    ``theiler`` samples left out) over ``octaves`` octaves below its range: its local slopes
    d ln C / d ln r (``result["r"]``, ``["slope"]``, NaN where a scale has too few pairs) and
    the plateau read from them (``["dimension"]``, ``["spread"]``, ``["scales"]``; None when
    there is none). TISEAN's ``d2`` and ``c2d``; ``pdamp analyze d2``."""
    return Report(*_native.correlation(_array(x), name, dim, delay, theiler, octaves))


def fnn(
    x: ArrayLike,
    *,
    dim: int = 1,
    max_dim: int = 5,
    delay: int = 1,
    ratio: float = 2.0,
    theiler: int = 0,
    dim_ratio: float = 10.0,
    threshold: float = 0.01,
    kennel: bool = False,
    threads: Optional[int] = None,
    name: str = "x",
) -> Report:
    """The fraction of false nearest neighbours of ``x`` for dimensions ``dim``..``max_dim``
    at ``delay`` (TISEAN's ``false_nearest -m -M -d -f -t``; ``pdamp analyze fnn``);
    ``threads`` defaults to every core."""
    return Report(
        *_native.fnn(
            _array(x), name, dim, max_dim, delay, ratio, theiler, dim_ratio, threshold,
            kennel, threads,
        )
    )


def lyapunov(
    x: ArrayLike,
    *,
    dim: int = 2,
    max_dim: int = 2,
    delay: int = 1,
    eps_min: Optional[float] = None,
    eps_max: Optional[float] = None,
    eps_count: int = 5,
    steps: int = 50,
    theiler: int = 0,
    reference: Optional[int] = None,
    dt: Optional[float] = None,
    threads: Optional[int] = None,
    name: str = "x",
) -> Report:
    """Kantz's S(Δn) of ``x`` and the maximal Lyapunov exponent from its linear scaling
    region, when there is one (TISEAN's ``lyap_k``; ``pdamp analyze lyapunov``); per second
    when ``dt`` (the sampling interval, s) is given."""
    return Report(
        *_native.lyapunov(
            _array(x), name, dim, max_dim, delay, eps_min, eps_max, eps_count, steps,
            theiler, reference, dt, threads,
        )
    )


def frf_fit(
    f: ArrayLike,
    x: ArrayLike,
    *,
    stiffness: float = 21_500.0,
    base_amplitude: float = 0.0045,
    damping: float = 7.6,
    weighting: str = "relative",
) -> Report:
    """The least-squares fit of (M_eff, C_eff) to the response amplitudes ``x`` (m) at the
    frequencies ``f`` (Hz) of a primary system of ``stiffness`` (N/m), ``damping`` (N s/m)
    and base amplitude (m) (``pdamp analyze frf-fit``)."""
    return Report(
        *_native.frf_fit(_array(f), _array(x), stiffness, base_amplitude, damping, weighting)
    )


def amplitude(t: ArrayLike, x: ArrayLike, freq: float, *, name: str = "x") -> Report:
    """The first-harmonic amplitude of ``x`` (at times ``t``) at ``freq`` Hz
    (``pdamp analyze amplitude``)."""
    return Report(*_native.amplitude(_array(t), _array(x), name, freq))


def regime(
    t: ArrayLike,
    x: ArrayLike,
    freq: float,
    *,
    v: Optional[ArrayLike] = None,
    transient: float = 0.0,
    name: str = "x",
) -> Report:
    """The regime of ``x`` (at uniform times ``t``) driven at ``freq`` Hz by the sweep's rule:
    period-k, quasi-periodic, chaotic or undecided, with the evidence (the Poincaré section
    and its shape, the spectrum's peaks, Kantz's exponent) from the forcing period nearest
    ``transient`` s on (``pdamp analyze regime``). ``v``: the velocity for the section
    (default: the differences of ``x``). ``r["regime"]["kind"]`` is the verdict."""
    vv = None if v is None else _array(v)
    return Report(*_native.regime(_array(t), _array(x), vv, name, freq, transient))


def generate(system: str, n: int = 20_000, *, dt: float = 0.01) -> "tuple[np.ndarray, float]":
    """A known system's series as ``pdamp generate`` writes it (x of "henon", "logistic",
    "lorenz", "rossler" or "sine"; flows sampled every ``dt``) and its sampling interval."""
    return _native.generate(system, n, dt)


def read_columns(path: Union[str, os.PathLike]) -> Dict[str, np.ndarray]:
    """The columns of a CSV file pdamp wrote, by header name, as float64 arrays."""
    header, columns = _native.read_columns(os.fspath(path))
    return dict(zip(header, columns))


class Scene:
    """A pdamp scene: the bundled paper scene (``Scene()``), a TOML file (``Scene(path)``),
    or the paper scene with the sections of a dict over it
    (``Scene({"excitation": {"frequency_hz": 13.0}})``). Every key is validated with the
    command line's messages (a :class:`SceneError`)."""

    def __init__(self, source: Union[None, str, os.PathLike, Mapping[str, Any]] = None) -> None:
        if source is None:
            self.toml = _native.scene_toml(_native.paper_scene())
        elif isinstance(source, Mapping):
            self.toml = _native.scene_with(_native.paper_scene(), json.dumps(dict(source)))
        else:
            path = Path(source)
            try:
                text = path.read_text()
            except OSError as e:
                err = SceneError(f"cannot read scene {path}: {e}")
                err.path = str(path)
                raise err from e
            self.toml = _native.scene_toml(text)

    def with_(self, sections: Mapping[str, Any]) -> "Scene":
        """This scene with the sections of ``sections`` over it."""
        s = Scene.__new__(Scene)
        s.toml = _native.scene_with(self.toml, json.dumps(dict(sections)))
        return s

    def to_dict(self) -> Dict[str, Dict[str, Any]]:
        """The scene as a dict of sections of keys."""
        return json.loads(_native.scene_json(self.toml))

    def __repr__(self) -> str:
        d = self.to_dict()
        return (
            f"Scene({d['particles']['count']} grains, {d['excitation']['frequency_hz']} Hz, "
            f"engine {d['run'].get('engine', 'reference')})"
        )


class Run:
    """A finished (or stopped) run: ``summary`` (``summary.json`` as a dict), ``complete``,
    ``out`` (its directory), ``series`` (the columns of ``series.csv`` as float64 arrays,
    read when first asked for) and ``frame()`` (the same as a pandas DataFrame)."""

    def __init__(self, summary: Dict[str, Any], out: Path) -> None:
        self.summary = summary
        self.complete: bool = bool(summary["complete"])
        self.out = out
        self._series: Optional[Dict[str, np.ndarray]] = None

    @property
    def series(self) -> Dict[str, np.ndarray]:
        if self._series is None:
            path = self.out / "series.csv"
            if not path.exists():
                raise FileError(f"{path}: no series.csv (a run with record=\"analysis\")")
            self._series = read_columns(path)
        return self._series

    def analyse(self, transient: Optional[float] = None) -> Dict[str, Any]:
        """The steady-state analysis a sweep makes of each frequency, of this run from
        ``transient`` s on (default a third of it): amplitudes (``x_half_pp_m``,
        ``x_first_harmonic_m``), the loss factor, the Poincaré section, the spectrum's peaks,
        the impacts and the regime verdict (``regime``), lists of numbers as arrays."""
        return _arrays(json.loads(_native.analyse(os.fspath(self.out), transient)))

    def frame(self) -> Any:
        """``series`` as a pandas DataFrame (pandas must be installed)."""
        import pandas as pd

        return pd.DataFrame(self.series)

    def __repr__(self) -> str:
        state = "complete" if self.complete else "INCOMPLETE"
        return f"Run({state}, {self.summary['frequency_hz']} Hz, {self.out})"


def _interactive() -> bool:
    if "ipykernel" in sys.modules:
        return True
    return bool(getattr(sys.stderr, "isatty", lambda: False)())


def _tqdm_progress() -> Optional[Callable[[str, float, float], None]]:
    try:
        from tqdm.auto import tqdm
    except ImportError:
        return None
    bars: Dict[str, Any] = {}

    def progress(phase: str, done: float, total: float) -> None:
        bar = bars.get(phase)
        if bar is None:
            for b in bars.values():
                b.close()
            unit = "step" if phase == "running" else "s"
            bar = bars[phase] = tqdm(total=total, desc=phase, unit=unit, unit_scale=True)
        bar.update(done - bar.n)
        if done >= total:
            bar.close()

    return progress


def _record_only(record: str) -> bool:
    """`record`: "full" (series.csv and the compact record) or "analysis" (the record only)."""
    if record not in ("full", "analysis"):
        err = OptionError(f'record: {record!r} is not one of "full", "analysis"')
        err.option = "record"
        raise err
    return record == "analysis"


def _progress(progress: Any) -> Optional[Callable[[str, float, float], None]]:
    """A callable as given, True for a tqdm bar, False for none, None for a bar when
    interactive (a terminal or Jupyter) and tqdm is installed."""
    if progress is None:
        return _tqdm_progress() if _interactive() else None
    if progress is True:
        return _tqdm_progress()
    if progress is False:
        return None
    return progress


def run(
    scene: Optional[Scene] = None,
    *,
    freq: Optional[float] = None,
    duration: Optional[float] = None,
    dt: Optional[float] = None,
    engine: Optional[str] = None,
    out: Union[None, str, os.PathLike] = None,
    cache: Union[None, str, os.PathLike] = None,
    record: str = "full",
    checkpoint_every: Optional[float] = None,
    snapshots: Optional[float] = None,
    force: bool = False,
    progress: Union[None, bool, Callable[[str, float, float], None]] = None,
) -> Run:
    """One run, as ``pdamp run`` makes it: ``scene`` (default the paper's) with the overrides
    (Hz, s, s, "reference" or "fast"), refused with a :class:`SceneError` where the command
    line refuses it (``force=True`` warns instead, as ``--force``), its bed settled or taken
    from ``cache`` (default ``$PDAMP_CACHE`` or ``.pdamp-cache``), written into ``out``
    (default a new temporary directory). ``record="analysis"`` keeps only the compact record.

    The GIL is released while it runs. Ctrl-C stops it: what it wrote is kept, flushed, its
    summary says it is incomplete, and KeyboardInterrupt is raised. ``progress``: a callable
    ``(phase, done, total)``, or True for a tqdm bar; by default a bar when interactive and
    tqdm is installed."""
    scene = scene if scene is not None else Scene()
    record_only = _record_only(record)
    out_dir = Path(out) if out is not None else Path(tempfile.mkdtemp(prefix="pdamp-run-"))
    cache_dir = Path(cache) if cache is not None else Path(_native.default_cache())
    progress = _progress(progress)
    summary = _native.run(
        scene.toml,
        os.fspath(out_dir),
        os.fspath(cache_dir),
        freq=freq,
        duration=duration,
        dt=dt,
        engine=engine,
        force=force,
        record_only=record_only,
        checkpoint_every=checkpoint_every,
        snapshots=snapshots,
        progress=progress,
    )
    r = Run(json.loads(summary), out_dir)
    if not r.complete:
        # As `pdamp run` exits 1: the run stopped before its end (a guard, a failed write);
        # what it wrote is kept.
        warnings.warn(f"pdamp run INCOMPLETE: {r.summary.get('stopped_because')}", RuntimeWarning, 2)
    return r


class Sweep:
    """A sweep's directory after :func:`sweep`: ``outcomes`` (per frequency run now: its
    ``outcome`` — "done", "skipped", "failed", "interrupted", "busy" — and ``message``),
    ``missing`` (the plan's frequencies without a result), ``complete``, ``out``, ``rows``
    (``sweep.csv`` by column: numbers as float64 arrays, text as lists) and ``frame()``. A
    sweep of the lumped or impact model reads ``sweep-lumped.csv`` or ``sweep-impact.csv``
    instead (``table``)."""

    def __init__(self, result: Dict[str, Any], out: Path) -> None:
        self.outcomes: list = result["outcomes"]
        self.missing: list = result["missing"]
        self.complete = not self.missing and all(
            o["outcome"] in ("done", "skipped") for o in self.outcomes
        )
        self.out = out
        self.table: Path = out / result.get("table", "sweep.csv")

    @property
    def rows(self) -> Dict[str, Any]:
        import csv

        with open(self.table, newline="") as f:
            lines = [l for l in f if not l.startswith("#")]
        table = list(csv.reader(lines))
        header, body = table[0], table[1:]
        columns: Dict[str, Any] = {}
        for k, name in enumerate(header):
            cells = [r[k] for r in body]
            try:
                columns[name] = np.array([float(c) if c else np.nan for c in cells])
            except ValueError:
                columns[name] = cells
        return columns

    def frame(self) -> Any:
        """The sweep's table as a pandas DataFrame (pandas must be installed)."""
        import pandas as pd

        return pd.read_csv(self.table, comment="#")

    def __repr__(self) -> str:
        state = "complete" if self.complete else f"INCOMPLETE ({len(self.missing)} missing)"
        return f"Sweep({len(self.outcomes)} frequencies, {state}, {self.out})"


def sweep(
    scene: Optional[Scene] = None,
    *,
    freqs: str = "5:25:1",
    duration: float = 0.6,
    transient: Optional[float] = None,
    dt: float = 1.75e-7,
    engine: Optional[str] = None,
    jobs: Optional[int] = None,
    out: Union[str, os.PathLike] = "pdamp-out/sweep",
    cache: Union[None, str, os.PathLike] = None,
    model: str = "dem",
    record: str = "full",
    start: str = "lumped",
    checkpoint_every: Optional[float] = None,
    force: bool = False,
    progress: Union[None, bool, Callable[[str, float, float], None]] = None,
) -> Sweep:
    """The frequency sweep, as ``pdamp sweep`` runs it, with its defaults: ``freqs`` as the
    command line takes them ("0.5:30:0.5", "5,7.5", or both), ``duration`` s each (the
    paper's is 196.83), the steady-state window from ``transient`` (default duration/3),
    ``jobs`` frequencies at a time (default all cores), ``model`` "dem", "auto", or the
    cheap "lumped" or "impact" (X(f) in seconds, into ``out/sweep-MODEL.csv``). With "dem"
    or "auto" it is resumable (the same call on the same ``out`` skips what is finished) and
    Ctrl-C stops it, keeping what it wrote; "lumped" and "impact" take seconds, so they
    simply run again, whole. The result is read from ``out/sweep.csv`` (or the model's
    table)."""
    scene = scene if scene is not None else Scene()
    record_only = _record_only(record)
    out_dir = Path(out)
    cache_dir = Path(cache) if cache is not None else Path(_native.default_cache())
    progress = _progress(progress)
    result = _native.sweep(
        scene.toml,
        freqs,
        os.fspath(out_dir),
        os.fspath(cache_dir),
        duration=duration,
        transient=transient,
        dt=dt,
        engine=engine,
        jobs=jobs,
        model=model,
        record_only=record_only,
        start=start,
        checkpoint_every=checkpoint_every,
        force=force,
        progress=progress,
    )
    return Sweep(json.loads(result), out_dir)


def estimate(
    scene: Optional[Scene] = None,
    *,
    freqs: str = "5:25:1",
    duration: float = 0.6,
    transient: Optional[float] = None,
    dt: float = 1.75e-7,
    engine: Optional[str] = None,
    jobs: Optional[int] = None,
    cache: Union[None, str, os.PathLike] = None,
    force: bool = False,
    progress: Union[None, bool, Callable[[str, float, float], None]] = None,
) -> Dict[str, Any]:
    """What :func:`sweep` with these arguments would cost, as ``pdamp sweep --estimate``
    gives it: per frequency (``frequencies``) the model ``--model auto`` would choose, the
    particle-steps and the core-hours from a one-period probe of its throughput on this core;
    the totals (``dem_core_hours``, ``auto_core_hours``) and the wall hours on ``jobs`` cores
    and as a Slurm array. The probes time this machine, so two calls differ by its noise."""
    scene = scene if scene is not None else Scene()
    cache_dir = Path(cache) if cache is not None else Path(_native.default_cache())
    result = _native.estimate(
        scene.toml,
        freqs,
        os.fspath(cache_dir),
        duration=duration,
        transient=transient,
        dt=dt,
        engine=engine,
        jobs=jobs,
        force=force,
        progress=_progress(progress),
    )
    return _arrays(json.loads(result))
