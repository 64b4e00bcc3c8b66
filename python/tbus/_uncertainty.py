"""``tbus.uncertainty``: the study over plausible vehicles (``tbus uncertainty``)
on this process's threads, a ``concurrent.futures`` executor, or a Dask cluster.

The Rust core decides everything: it draws the design (``_tbus.uncertainty_plan``),
evaluates any subset of its points (``_tbus.uncertainty_evaluate``, on whatever
worker holds them) and builds the report from all outcomes
(``_tbus.uncertainty_report``). Python only ships points out and outcomes back,
so the report equals the command line's for the same inputs (``timing`` apart).
"""

from __future__ import annotations

import concurrent.futures
import json
import math
import numbers
import os
import time
from typing import Any

from . import _tbus
from ._errors import InputError


class UncertaintyResult:
    """A study's result: ``report`` (the content of ``report.json`` as a dict),
    ``markdown`` (``report.md``), ``parameters`` (the uncertain entries' names)
    and, when ``out`` was given, the directory ``out`` it was written to."""

    __slots__ = ("report", "markdown", "parameters", "out")

    def __init__(self, report: dict, markdown: str, parameters: list[str], out: str | None):
        self.report = report
        self.markdown = markdown
        self.parameters = parameters
        self.out = out

    def fraction(self, k: int) -> float | None:
        """The fraction of plausible vehicles in which conclusion ``k`` (1–4) holds."""
        return self.report["conclusions"][k - 1]["fraction"]

    def __repr__(self) -> str:
        r = self.report
        return f"tbus.UncertaintyResult({r['runs']} vehicles, {len(r['failed'])} failed)"


def _count(name: str, x: Any, lo: int) -> int:
    if isinstance(x, bool) or not isinstance(x, numbers.Integral) or x < lo:
        raise InputError(f"{name}: expected an integer ≥ {lo}, got {x!r}", name)
    return int(x)


def _flag(name: str, x: Any) -> bool:
    if not isinstance(x, bool):
        raise InputError(f"{name}: expected a bool, got {x!r}", name)
    return x


def _eval_chunk(vehicle, track, settings, opts, units, linear):
    """Runs one chunk of points (on a worker, one thread): their outcomes."""
    from . import _trk, _veh

    return _tbus.uncertainty_evaluate(_veh(vehicle), _trk(track), settings, opts, units, linear, 1)


def _failed(msg: str):
    return (False, {}, [], [], msg)


def uncertainty(
    vehicle=None,
    track=None,
    *,
    samples: int = 64,
    seed: int = 1,
    sampling: str = "lhs",
    models: str = "both",
    sobol_indices: bool = False,
    rankings: bool = False,
    vary_public: bool = False,
    bootstrap: int = 200,
    control_factor: int = 10,
    executor: Any = None,
    chunk_size: int | None = None,
    out: str | os.PathLike | None = None,
    speed: float = 40.0,
    sample_rate: float = 1000.0,
    t_end: float | None = None,
    method: str = "dopri5",
    rtol: float = 1e-6,
    atol: float | None = None,
) -> UncertaintyResult:
    """``tbus uncertainty``: the vehicle's ``[[uncertainty]]`` entries sampled
    (``samples`` vehicles, ``sampling`` ``"lhs"`` or ``"sobol"``, seeded; with
    ``sobol_indices`` the N·(k + 2) vehicles of a Saltelli design), each run with
    ``models`` (``"both"`` or ``"linear"``), plus ``control_factor`` × N
    linear-only vehicles as the control variate of the 29-body means.

    ``executor``: ``None`` runs on this process's threads (one per core); a
    ``concurrent.futures.Executor`` or a ``dask.distributed.Client`` gets the
    points in chunks of ``chunk_size`` (default: about four chunks per worker),
    each run by the Rust core on one thread of its worker. A failed vehicle — or a
    chunk whose worker failed for good — is recorded with its message and left out
    of the estimates, never an exception. ``out``: also write the directory
    ``tbus uncertainty --out`` writes (``report.md``, ``report.json``,
    ``samples.csv``, histograms).
    """
    from . import Track, Vehicle, _of, _real, _str, _trk, _veh
    from ._sweep import _is_dask_client, _workers

    _of("vehicle", vehicle, Vehicle)
    _of("track", track, Track)
    settings = (
        _count("samples", samples, 1),
        _count("seed", seed, 0),
        _str("sampling", sampling),
        _flag("sobol_indices", sobol_indices),
        _str("models", models),
        _flag("rankings", rankings),
        _flag("vary_public", vary_public),
        _count("bootstrap", bootstrap, 0),
        _count("control_factor", control_factor, 0),
    )
    opts = (
        _real("speed", speed),
        _real("sample_rate", sample_rate),
        _real("t_end", t_end, optional=True),
        _str("method", method),
        _real("rtol", rtol),
        _real("atol", atol, optional=True),
    )
    if chunk_size is not None:
        chunk_size = _count("chunk_size", chunk_size, 1)
    if out is not None and not isinstance(out, (str, os.PathLike)):
        raise InputError(f"out: expected a path, got {type(out).__name__}", "out")
    v, tr = _veh(vehicle), _trk(track)
    units, control_units, names = _tbus.uncertainty_plan(v, tr, settings, opts)

    dask = _is_dask_client(executor)
    if executor is None:
        threads = os.cpu_count() or 1
        t0 = time.perf_counter()
        outcomes = _tbus.uncertainty_evaluate(v, tr, settings, opts, units, False, 0)
        t1 = time.perf_counter()
        control = _tbus.uncertainty_evaluate(v, tr, settings, opts, control_units, True, 0)
        t2 = time.perf_counter()
    elif dask or isinstance(executor, concurrent.futures.Executor):
        threads = _workers(executor, dask)
        size = chunk_size or max(1, math.ceil(len(units) / (4 * threads)))

        def spread(pts, linear, size):
            chunks = [pts[i : i + size] for i in range(0, len(pts), size)]
            if dask:
                futs = [
                    executor.submit(_eval_chunk, vehicle, track, settings, opts, c, linear, pure=False)
                    for c in chunks
                ]
            else:
                futs = [executor.submit(_eval_chunk, vehicle, track, settings, opts, c, linear) for c in chunks]
            rows = []
            for c, f in zip(chunks, futs):
                try:
                    rows.extend(f.result())
                except Exception as e:  # the chunk's worker failed for good
                    msg = f"chunk failed on its worker: {type(e).__name__}: {e}".replace("\n", " ")
                    rows.extend([_failed(msg)] * len(c))
            return rows

        t0 = time.perf_counter()
        outcomes = spread(units, False, size)
        t1 = time.perf_counter()
        # The linear runs are ~500 times cheaper: bigger chunks for the same overhead.
        csize = chunk_size or max(1, math.ceil(len(control_units) / (4 * threads)))
        control = spread(control_units, True, csize) if control_units else []
        t2 = time.perf_counter()
    else:
        raise InputError(
            f"executor: expected None, a concurrent.futures.Executor or a "
            f"dask.distributed.Client, got {type(executor).__name__}",
            "executor",
        )
    timing = {"runs_s": t1 - t0, "control_runs_s": t2 - t1, "threads": float(threads)}
    out_s = None if out is None else os.fspath(out)
    report, md = _tbus.uncertainty_report(v, tr, settings, opts, outcomes, control, timing, out_s)
    return UncertaintyResult(json.loads(report), md, list(names), out_s)
