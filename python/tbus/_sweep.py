"""``tbus.sweep``: grid points on this process's threads, a
``concurrent.futures`` executor, or a Dask cluster; rows in grid order."""

from __future__ import annotations

import concurrent.futures
import itertools
import math
import numbers
from typing import Any, Iterable, Mapping, Sequence

import numpy as np

from . import _tbus
from ._errors import InputError

#: Metric columns of a sweep row (as in ``tbus sweep``'s CSV): max |x| (m) and the
#: envelope decay rate σ (1/s, NaN when none could be fitted) of z, z1, z2, z3.
METRIC_COLUMNS: list[str] = list(_tbus.sweep_metric_columns())

_MODELS = {"linear": ["linear"], "nonlinear": ["nonlinear"], "both": ["linear", "nonlinear"]}


def grid(axes: Mapping[str, Iterable[float]]) -> list[dict[str, float]]:
    """The Cartesian product of ``axes`` (``{"speed": [...], "path": [...]}``),
    first key outermost — with ``speed`` first, the order of ``tbus sweep``."""
    if not isinstance(axes, Mapping):
        raise InputError(f"axes: expected a dict of name -> values, got {type(axes).__name__}", "axes")
    names = list(axes)
    values = []
    for n in names:
        try:
            values.append(list(axes[n]))
        except TypeError:
            raise InputError(f"{n}: expected a list of numbers", n) from None
    return [dict(zip(names, p)) for p in itertools.product(*values)]


class SweepResult:
    """A sweep's table: one row per grid point and model, in grid order.

    ``columns`` names the columns of the 2-D float array ``values``: ``index``
    (grid index), ``speed_kmh``, each parameter path, ``status`` (1.0 ok, 0.0
    failed), then :data:`METRIC_COLUMNS` (NaN in a failed row). ``models`` and
    ``messages`` hold each row's model and error message (``""`` when ok).
    """

    __slots__ = ("columns", "values", "models", "messages")

    def __init__(self, columns, values, models, messages):
        self.columns = columns
        self.values = values
        self.models = models
        self.messages = messages

    @property
    def status(self) -> list[str]:
        """``"ok"`` or ``"error"`` per row."""
        k = self.columns.index("status")
        return ["ok" if s == 1.0 else "error" for s in self.values[:, k]]

    def column(self, name: str) -> np.ndarray:
        """One column of ``values`` by name."""
        return self.values[:, self.columns.index(name)]

    def to_pandas(self):
        """A ``pandas.DataFrame`` with the columns of ``tbus sweep``'s CSV
        (``model`` and ``status`` as text, ``message`` last)."""
        import pandas as pd

        df = pd.DataFrame(self.values, columns=self.columns)
        df["index"] = df["index"].astype(int)
        k = self.columns.index("status")
        df.insert(k, "model", self.models)
        df["status"] = self.status
        df["message"] = self.messages
        return df

    def __len__(self) -> int:
        return len(self.values)

    def __repr__(self) -> str:
        failed = sum(1 for s in self.status if s != "ok")
        return f"tbus.SweepResult({len(self.values)} rows, {failed} failed)"


def _points(grid_: Any) -> tuple[list[tuple[float, list[tuple[str, float]]]], list[str]]:
    if isinstance(grid_, (str, bytes)) or not isinstance(grid_, Sequence):
        raise InputError(f"grid: expected a list of dicts, got {type(grid_).__name__}", "grid")
    points, paths = [], []
    for i, g in enumerate(grid_):
        if not isinstance(g, Mapping):
            raise InputError(f"grid[{i}]: expected a dict, got {type(g).__name__}", f"grid[{i}]")
        if "speed" not in g:
            raise InputError(f"grid[{i}]: no `speed` (km/h)", f"grid[{i}].speed")
        p = []
        for k, v in g.items():
            f = f"grid[{i}].{k}"
            if not isinstance(k, str):
                raise InputError(f"{f}: a key must be a parameter path (a string)", f)
            if isinstance(v, bool) or not isinstance(v, numbers.Real) or not math.isfinite(float(v)):
                raise InputError(f"{f}: {v!r} is not a finite number", f)
            if k != "speed":
                p.append((k, float(v)))
                if k not in paths:
                    paths.append(k)
        points.append((float(g["speed"]), p))
    return points, paths


def _run_chunk(vehicle, track, points, models, opts, jobs):
    """Runs one chunk (on a worker): rows ``(ok, metrics, message)``."""
    from . import _trk, _veh

    return _tbus.sweep_points(_veh(vehicle), _trk(track), points, models, *opts, jobs)


def _is_dask_client(x: Any) -> bool:
    try:
        from distributed import Client
    except ImportError:
        return False
    return isinstance(x, Client)


def sweep(
    grid: Sequence[Mapping[str, float]],
    *,
    models: str = "linear",
    executor: Any = None,
    vehicle=None,
    track=None,
    chunk_size: int | None = None,
    sample_rate: float = 1000.0,
    t_end: float | None = None,
    method: str = "dopri5",
    rtol: float = 1e-6,
    atol: float | None = None,
) -> SweepResult:
    """Runs the grid points (dicts of ``speed`` in km/h and vehicle parameter
    paths, see :func:`grid`) with ``models`` (``"linear"``, ``"nonlinear"`` or
    ``"both"``), the rows of ``tbus sweep``.

    ``executor``: ``None`` runs on this process's threads (one per core); a
    ``concurrent.futures.Executor`` or a ``dask.distributed.Client`` gets the points
    in chunks of ``chunk_size`` (default: about four chunks per worker), each
    chunk run by the Rust core on one thread of the worker. The rows come back in
    grid order; a failed point — or a chunk whose worker failed for good — is a row
    with status 0 and its message, never an exception.
    """
    from . import Track, Vehicle, _of, _real, _str

    _of("vehicle", vehicle, Vehicle)
    _of("track", track, Track)
    if models not in _MODELS:
        raise InputError(f"models: `{models}` is not linear, nonlinear or both", "models")
    ms = _MODELS[models]
    points, paths = _points(grid)
    opts = (
        _real("sample_rate", sample_rate),
        _real("t_end", t_end, optional=True),
        _str("method", method),
        _real("rtol", rtol),
        _real("atol", atol, optional=True),
    )
    if chunk_size is not None and (
        isinstance(chunk_size, bool) or not isinstance(chunk_size, numbers.Integral) or chunk_size < 1
    ):
        raise InputError(f"chunk_size: expected a positive integer, got {chunk_size!r}", "chunk_size")
    # Paths are checked before any work, as `tbus sweep` does.
    from . import _veh

    _veh(vehicle).check_paths(paths)

    dask = _is_dask_client(executor)
    if executor is None:
        rows = _run_chunk(vehicle, track, points, ms, opts, 0)
    elif dask or isinstance(executor, concurrent.futures.Executor):
        if chunk_size is None:
            workers = _workers(executor, dask)
            chunk_size = max(1, math.ceil(len(points) / (4 * workers)))
        chunks = [points[i : i + chunk_size] for i in range(0, len(points), chunk_size)]
        if dask:
            futs = [
                executor.submit(_run_chunk, vehicle, track, c, ms, opts, 1, pure=False)
                for c in chunks
            ]
        else:
            futs = [executor.submit(_run_chunk, vehicle, track, c, ms, opts, 1) for c in chunks]
        rows = []
        for c, f in zip(chunks, futs):
            try:
                rows.extend(f.result())
            except Exception as e:  # a chunk's worker failed for good: error rows
                msg = f"chunk failed on its worker: {type(e).__name__}: {e}".replace("\n", " ")
                rows.extend([(False, [math.nan] * len(METRIC_COLUMNS), msg)] * (len(c) * len(ms)))
    else:
        raise InputError(
            f"executor: expected None, a concurrent.futures.Executor or a "
            f"dask.distributed.Client, got {type(executor).__name__}",
            "executor",
        )

    columns = ["index", "speed_kmh", *paths, "status", *METRIC_COLUMNS]
    values = np.full((len(rows), len(columns)), np.nan)
    row_models, messages = [], []
    k0 = columns.index("status")
    for r, (ok, metrics, msg) in enumerate(rows):
        i = r // len(ms)
        speed, p = points[i]
        values[r, 0] = i
        values[r, 1] = speed
        for path, x in p:
            values[r, 2 + paths.index(path)] = x
        values[r, k0] = 1.0 if ok else 0.0
        values[r, k0 + 1 :] = metrics
        row_models.append(ms[r % len(ms)])
        messages.append(msg)
    return SweepResult(columns, values, row_models, messages)


def _workers(executor: Any, dask: bool) -> int:
    if dask:
        try:
            return max(1, len(executor.scheduler_info().get("workers", {})))
        except Exception:
            return 1
    return max(1, getattr(executor, "_max_workers", 1) or 1)
