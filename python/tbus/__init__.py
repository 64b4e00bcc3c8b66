"""Trolleybus vertical dynamics from Python: the Rust core of the ``tbus`` program.

Every run function defaults to the default study's inputs (the embedded ŠKODA 21 Tr
vehicle data, the paper's ŠKODA VÝZKUM test track, 40 km/h, the track's default end
time — 9 s there —, 1 kHz), so ``tbus.linear()`` alone reproduces ``tbus linear``.
The functions build the same inputs as the command line and call the same Rust
code, so their numbers equal the CLI's CSV bit for bit. Each run releases the GIL:
threads run in parallel.

Units: SI throughout (m, rad, s, N); speed in km/h as on the command line. Signs:
displacements from static equilibrium, positive up; θ nose down; φ left side up.

Errors: :class:`InputError` (``.field`` names the argument, file or parameter path)
and :class:`SolverError` (a run that failed); never a crash of the interpreter.
"""

from __future__ import annotations

import json
import math
import numbers
import os
from typing import Any, Mapping

import numpy as np

from . import _tbus
from ._errors import InputError, SolverError, TbusError

__all__ = [
    "InputError",
    "SolverError",
    "TbusError",
    "Vehicle",
    "Params7",
    "Track",
    "Result",
    "linear",
    "mbs",
    "mbs_model",
    "excitation",
    "study",
    "modes",
    "spectral",
    "comfort",
    "wheel_loads",
    "psd",
    "frf",
    "sweep",
    "grid",
    "SweepResult",
    "uncertainty",
    "UncertaintyResult",
]

__version__ = "0.1.0"


def _real(name: str, x: Any, *, optional: bool = False) -> float | None:
    """``x`` as a finite float, or :class:`InputError` naming ``name``."""
    if x is None and optional:
        return None
    if isinstance(x, bool) or not isinstance(x, numbers.Real):
        raise InputError(f"{name}: expected a number, got {type(x).__name__} {x!r}", name)
    v = float(x)
    if not math.isfinite(v):
        raise InputError(f"{name}: {v} is not a finite number", name)
    return v


def _str(name: str, x: Any) -> str:
    if not isinstance(x, str):
        raise InputError(f"{name}: expected a string, got {type(x).__name__} {x!r}", name)
    return x


def _path(name: str, x: Any) -> str:
    if not isinstance(x, (str, os.PathLike)):
        raise InputError(f"{name}: expected a path, got {type(x).__name__} {x!r}", name)
    p = os.fspath(x)
    if not os.path.isfile(p):
        raise InputError(f"{name}: cannot read {p}: no such file", name)
    return p


def _of(name: str, x: Any, cls: type) -> Any:
    """The native object of a wrapper argument (``None`` stays ``None``)."""
    if x is None:
        return None
    if not isinstance(x, cls):
        raise InputError(
            f"{name}: expected a tbus.{cls.__name__} or None, got {type(x).__name__}", name
        )
    return x._native


_DEFAULT: dict[str, Any] = {}


def _veh(x: Any) -> Any:
    """The native vehicle of an argument; ``None``: the embedded data set (one
    per process, so that its derived 7-DOF set is derived once)."""
    if x is None:
        if "vehicle" not in _DEFAULT:
            _DEFAULT["vehicle"] = _tbus.Vehicle.default()
        return _DEFAULT["vehicle"]
    return _of("vehicle", x, Vehicle)


def _trk(x: Any) -> Any:
    """The native track of an argument; ``None``: the paper's track."""
    if x is None:
        if "track" not in _DEFAULT:
            _DEFAULT["track"] = _tbus.Track.paper()
        return _DEFAULT["track"]
    return _of("track", x, Track)


class Vehicle:
    """A vehicle data set (the ``--vehicle`` TOML schema)."""

    __slots__ = ("_native",)

    def __init__(self, native: Any) -> None:
        self._native = native

    @staticmethod
    def default() -> "Vehicle":
        """The embedded ŠKODA 21 Tr reference data (the CLI's default)."""
        return Vehicle(_tbus.Vehicle.default())

    @staticmethod
    def from_file(path: str | os.PathLike) -> "Vehicle":
        """A vehicle data file (TOML), read as ``tbus --vehicle FILE`` reads it."""
        return Vehicle(_tbus.Vehicle.from_file(_path("path", path)))

    @staticmethod
    def from_toml(text: str) -> "Vehicle":
        """A vehicle data set from TOML text."""
        return Vehicle(_tbus.Vehicle.from_toml(_str("text", text)))

    def with_params(self, params: Mapping[str, float]) -> "Vehicle":
        """A copy with numbers set at dotted paths, the paths of ``tbus sweep
        --param`` (``{"tyre_models.front.damping": 1200.0}``); the data set is
        validated again (:class:`InputError` naming the path otherwise)."""
        if not isinstance(params, Mapping):
            raise InputError(
                f"params: expected a dict of path -> number, got {type(params).__name__}",
                "params",
            )
        items = [(_str("params (a key)", k), _real(str(k), v)) for k, v in params.items()]
        return Vehicle(self._native.with_params(items))

    def seven_dof(self) -> "Params7":
        """The derived 7-DOF parameter set (as ``tbus linear`` uses without
        ``--params``)."""
        return Params7(self._native.seven_dof())

    def to_toml(self) -> str:
        """The data set as TOML text."""
        return self._native.to_toml()

    def __reduce__(self):
        if self._native.is_default:
            return (Vehicle.default, ())
        return (Vehicle.from_toml, (self.to_toml(),))

    def __repr__(self) -> str:
        return "tbus." + repr(self._native)


class Params7:
    """A 7-DOF parameter set (the ``tbus linear --params`` TOML schema)."""

    __slots__ = ("_native",)

    def __init__(self, native: Any) -> None:
        self._native = native

    @staticmethod
    def from_file(path: str | os.PathLike) -> "Params7":
        """A 7-DOF parameter file, read as ``tbus linear --params FILE`` reads it."""
        return Params7(_tbus.Params7.from_file(_path("path", path)))

    def to_toml(self) -> str:
        """The set as TOML text."""
        return self._native.to_toml()

    def __repr__(self) -> str:
        return "tbus." + repr(self._native)


class Track:
    """A road (the ``--track`` TOML schema); x along the road (m), the vehicle's
    front axle at x = 0 at t = 0; left wheel track y > 0."""

    __slots__ = ("_native", "_file")

    def __init__(self, native: Any, file: str | None = None) -> None:
        self._native = native
        self._file = file

    @staticmethod
    def paper() -> "Track":
        """The ŠKODA VÝZKUM test track of the paper (three obstacle II; the
        default)."""
        return Track(_tbus.Track.paper())

    @staticmethod
    def from_file(path: str | os.PathLike) -> "Track":
        """A track file, read as ``tbus --track FILE`` reads it."""
        p = _path("path", path)
        return Track(_tbus.Track.from_file(p), os.path.abspath(p))

    @staticmethod
    def iso8608(
        cls: str,
        length: float,
        seed: int = 0,
        *,
        n_min: float = 0.011,
        n_max: float = 2.83,
        waviness: float = 2.0,
        x0: float = 5.0,
        fade: float | None = None,
    ) -> "Track":
        """An ISO 8608 random road of class ``cls`` (``"A"``…``"H"``, class
        centre) on both wheel tracks, from ``x0`` (m, ahead of the front axle at
        t = 0, so that the runs start at rest on a flat road) over ``length`` m;
        band ``n_min``…``n_max`` (cycles/m), waviness w, generator ``seed``;
        faded in and out over ``fade`` m (default min(5, length/4))."""
        if fade is None and isinstance(length, numbers.Real):
            fade = min(5.0, float(length) / 4.0)
        if isinstance(seed, bool) or not isinstance(seed, numbers.Integral) or seed < 0:
            raise InputError(f"seed: expected a non-negative integer, got {seed!r}", "seed")
        return Track(
            _tbus.Track.iso8608(
                _str("cls", cls),
                _real("length", length),
                int(seed),
                _real("n_min", n_min),
                _real("n_max", n_max),
                _real("waviness", waviness),
                _real("x0", x0),
                _real("fade", fade),
            )
        )

    @staticmethod
    def from_profile(x: Any, left: Any, right: Any) -> "Track":
        """A measured profile: heights ``left`` and ``right`` (m) at positions
        ``x`` (m, strictly increasing), linear between samples, flat outside."""
        arrs = [_signal(name, a) for name, a in (("x", x), ("left", left), ("right", right))]
        if not (len(arrs[0]) == len(arrs[1]) == len(arrs[2])):
            raise InputError("x, left, right: lengths differ", "x")
        return Track(_tbus.Track.from_profile(*arrs))

    @property
    def name(self) -> str:
        """The track's name."""
        return self._native.name

    def to_toml(self) -> str:
        """The track as TOML text."""
        return self._native.to_toml()

    def __reduce__(self):
        if self._file is not None:
            return (Track.from_file, (self._file,))
        if self._native.source.startswith("embedded"):
            return (Track.paper, ())
        return (_track_from_toml, (self.to_toml(), self._native.source))

    def __repr__(self) -> str:
        return "tbus." + repr(self._native)


def _track_from_toml(text: str, source: str) -> Track:
    return Track(_tbus.Track.from_toml(text, source))


class Result:
    """A time history: ``t`` (s, 1-D), ``values`` (2-D, one row per sample, one
    column per name in ``columns``), ``stats`` (integrator statistics of a
    multibody run, else ``None``)."""

    __slots__ = ("t", "values", "columns", "stats")

    def __init__(self, t: np.ndarray, values: np.ndarray, columns: list[str], stats: dict | None = None):
        self.t = t
        self.values = values
        self.columns = list(columns)
        self.stats = stats

    def channel(self, name: str) -> np.ndarray:
        """One column by name (a view of ``values``)."""
        try:
            k = self.columns.index(name)
        except ValueError:
            raise InputError(
                f"name: no channel `{name}` (channels: {', '.join(self.columns)})", "name"
            ) from None
        return self.values[:, k]

    def to_pandas(self):
        """A ``pandas.DataFrame`` indexed by ``t`` (needs pandas)."""
        import pandas as pd

        return pd.DataFrame(self.values, columns=self.columns, index=pd.Index(self.t, name="t"))

    def __len__(self) -> int:
        return len(self.t)

    def __repr__(self) -> str:
        return f"tbus.Result({len(self.t)} samples × {len(self.columns)} columns)"


def _opts(speed, sample_rate, t_end):
    return (_real("speed", speed), _real("sample_rate", sample_rate), _real("t_end", t_end, optional=True))


def _integ(method, rtol, atol):
    return (_str("method", method), _real("rtol", rtol), _real("atol", atol, optional=True))


def linear(
    vehicle: Vehicle | None = None,
    track: Track | None = None,
    *,
    params: Params7 | None = None,
    speed: float = 40.0,
    sample_rate: float = 1000.0,
    t_end: float | None = None,
) -> Result:
    """The linear analytical 7-DOF model over the track (``tbus linear``):
    columns z, theta, phi (car body, m / rad), z1, z2, z3, phi3 (axles)."""
    v, tr = _veh(vehicle), _trk(track)
    p = _of("params", params, Params7)
    t, values, cols = _tbus.linear(v, tr, p, *_opts(speed, sample_rate, t_end))
    return Result(t, values, cols)


def mbs(
    vehicle: Vehicle | None = None,
    track: Track | None = None,
    *,
    variant: str = "nonlinear",
    method: str = "dopri5",
    rtol: float = 1e-6,
    atol: float | None = None,
    speed: float = 40.0,
    sample_rate: float = 1000.0,
    t_end: float | None = None,
) -> Result:
    """The 29-body multibody trolleybus (``tbus mbs --variant V``): variant one of
    nonlinear, linear, linear-dampers, linear-air-springs, linear-tyre-stiffness,
    no-lift-off; method dopri5, esdirk or bdf; ``atol`` default 1e-6."""
    v, tr = _veh(vehicle), _trk(track)
    (t, values, cols), stats = _tbus.mbs(
        v, tr, _str("variant", variant), *_opts(speed, sample_rate, t_end), *_integ(method, rtol, atol)
    )
    return Result(t, values, cols, json.loads(stats))


def mbs_model(
    model: str | os.PathLike | Mapping[str, Any],
    track: Track | None = None,
    *,
    equilibrium: bool = False,
    method: str = "dopri5",
    rtol: float = 1e-6,
    atol: float | None = None,
    speed: float = 40.0,
    sample_rate: float = 1000.0,
    t_end: float | None = None,
) -> Result:
    """A generic ``mbs`` model (``tbus mbs --model FILE``): a TOML or JSON file, or
    a dict in the same schema (sent as JSON). ``equilibrium``: start from the
    static equilibrium on a flat road. ``atol`` default 1e-9."""
    tr = _trk(track)
    if not isinstance(equilibrium, bool):
        raise InputError(f"equilibrium: expected a bool, got {equilibrium!r}", "equilibrium")
    args = (*_opts(speed, sample_rate, t_end), *_integ(method, rtol, atol))
    if isinstance(model, Mapping):
        import tempfile

        with tempfile.TemporaryDirectory(prefix="tbus-model-") as d:
            p = os.path.join(d, "model.json")
            with open(p, "w", encoding="utf-8") as f:
                json.dump(model, f)
            (t, values, cols), stats = _tbus.mbs_model(p, tr, equilibrium, *args)
    else:
        (t, values, cols), stats = _tbus.mbs_model(_path("model", model), tr, equilibrium, *args)
    return Result(t, values, cols, json.loads(stats))


def excitation(
    vehicle: Vehicle | None = None,
    track: Track | None = None,
    *,
    speed: float = 40.0,
    sample_rate: float = 1000.0,
    t_end: float | None = None,
) -> Result:
    """The kinematic excitation of every tyre (``tbus excitation``): columns
    ``h_<tyre>`` (m) and ``hd_<tyre>`` (m/s)."""
    v, tr = _veh(vehicle), _trk(track)
    t, values, cols = _tbus.excitation(v, tr, *_opts(speed, sample_rate, t_end))
    return Result(t, values, cols)


def study(
    vehicle: Vehicle | None = None,
    track: Track | None = None,
    *,
    method: str = "dopri5",
    rtol: float = 1e-6,
    atol: float | None = None,
    speed: float = 40.0,
    sample_rate: float = 1000.0,
    t_end: float | None = None,
) -> dict:
    """Both models and the report (``tbus study``): the content of
    ``report.json`` as a dict (without its ``provenance``)."""
    v, tr = _veh(vehicle), _trk(track)
    return json.loads(_tbus.study(v, tr, *_opts(speed, sample_rate, t_end), *_integ(method, rtol, atol)))


def modes(vehicle: Vehicle | None = None) -> dict:
    """Natural modes of both models about static equilibrium (``tbus modes
    --json``): ``{"linear": [...], "nonlinear": [...]}``, each mode with
    ``frequency_hz``, ``damped_hz``, ``damping_ratio``, ``dominant``."""
    return json.loads(_tbus.modes(_veh(vehicle)))


def spectral(
    cls: str,
    vehicle: Vehicle | None = None,
    *,
    speed: float = 40.0,
    n_min: float = 0.011,
    n_max: float = 2.83,
    waviness: float = 2.0,
    points: int = 2000,
) -> dict:
    """Stationary response of the 7-DOF model to an ISO 8608 random road of class
    ``cls`` (``tbus spectral --class C --json``), exactly from H(iω): the JSON
    record (``channels`` with each channel's ``rms`` and, for vertical
    accelerations, the ISO 2631-1 Wk-weighted ``a_w`` in m/s²) plus ``f`` (Hz),
    ``road`` (the road's PSD, m²/Hz), ``columns`` and ``psd`` (one-sided PSDs,
    one column per channel, unit²/Hz) as numpy arrays."""
    if isinstance(points, bool) or not isinstance(points, numbers.Integral) or points < 0:
        raise InputError(f"points: expected a non-negative integer, got {points!r}", "points")
    js, csv = _tbus.spectral(
        _veh(vehicle), _str("cls", cls), _real("speed", speed), _real("n_min", n_min),
        _real("n_max", n_max), _real("waviness", waviness), int(points),
    )
    out = json.loads(js)
    out.pop("psd_csv", None)
    lines = [l for l in csv.splitlines() if l and not l.startswith("#")]
    header = lines[0].split(",")
    data = np.array([[float(x) for x in l.split(",")] for l in lines[1:]])
    out["f"] = data[:, 0]
    out["road"] = data[:, 1]
    out["columns"] = header[2:]
    out["psd"] = data[:, 2:]
    return out


def _signal(name: str, x: Any) -> list:
    """A finite 1-D array of numbers as a list (the field named in errors)."""
    try:
        v = np.asarray(x, dtype=np.float64)
    except (TypeError, ValueError) as e:
        raise InputError(f"{name}: not an array of numbers ({e})", name) from None
    if v.ndim != 1:
        raise InputError(f"{name}: expected a 1-D array, got shape {v.shape}", name)
    bad = np.flatnonzero(~np.isfinite(v))
    if bad.size:
        raise InputError(f"{name}[{bad[0]}]: {v[bad[0]]} is not finite", name)
    return v.tolist()


def _count(name: str, x: Any) -> int:
    if isinstance(x, bool) or not isinstance(x, numbers.Integral) or x < 0:
        raise InputError(f"{name}: expected a non-negative integer, got {x!r}", name)
    return int(x)


def comfort(a: Any, sample_rate: float, weighting: str = "Wk") -> dict:
    """ISO 2631-1 comfort figures of one acceleration record ``a`` (m/s²; rad/s²
    for ``We``) sampled at ``sample_rate`` Hz, weighted with ``weighting`` (``Wk``
    vertical, ``Wd`` horizontal, ``Wc``, ``We``, ``Wf``, ``Wj``; exact frequency-
    domain weighting, as the study's ``comfort`` figures): ``a_w`` (weighted RMS),
    ``vdv`` (m/s^1.75), ``mtvv`` (1 s running RMS), ``peak``, ``crest_factor``,
    the MTVV and VDV ratios with their ISO limits, and the comfort
    ``categories`` of ``a_w``."""
    js = _tbus.comfort(_signal("a", a), _real("sample_rate", sample_rate), _str("weighting", weighting))
    return json.loads(js)


def wheel_loads(force: Any, sample_rate: float, static_load: float, contact: Any = None) -> dict:
    """Wheel-load figures of one tyre force record ``force`` (N) at ``sample_rate``
    Hz with static load ``static_load`` (N, > 0): ``dlc`` (dynamic load
    coefficient σ_F / F_static), ``mean``, ``std_dev``, ``min``, ``max``,
    ``time_off_road`` (s) and ``lift_offs`` (from ``contact``, 0/1 per sample,
    when given; else from a zero force)."""
    c = None
    if contact is not None:
        c = [bool(v) for v in _signal("contact", contact)]
    js = _tbus.wheel_loads(
        _signal("force", force), _real("sample_rate", sample_rate), _real("static_load", static_load), c
    )
    return json.loads(js)


def psd(x: Any, sample_rate: float, segment: int | None = None) -> dict:
    """Welch PSD of ``x`` at ``sample_rate`` Hz (``tbus psd``'s estimator: Hann
    window, 50 % overlap, mean removed per segment): ``f`` (Hz) and ``psd``
    (one-sided, unit²/Hz) as numpy arrays, with ``window``, ``segment``,
    ``averages``, ``resolution_hz`` and ``enbw_hz``. ``segment`` defaults, as in
    ``tbus psd``, to the largest power of two that fits four times in ``x``."""
    v = _signal("x", x)
    if segment is None:
        segment = 2
        while segment * 2 * 4 <= len(v):
            segment *= 2
    f, p, facts = _tbus.psd(v, _real("sample_rate", sample_rate), _count("segment", segment))
    out = json.loads(facts)
    out["f"] = f
    out["psd"] = p
    return out


def frf(
    vehicle: Vehicle | None = None,
    *,
    input: str = "in-phase",
    speed: float = 40.0,
    points: int = 400,
    model: str = "linear",
) -> dict:
    """Transmissibility of every output channel per metre of road height
    (``tbus frf``): ``input`` ``in-phase``, ``anti-phase`` or ``tyre:NAME``, the
    wheelbase delay at ``speed`` km/h, ``points`` frequencies on a log grid from
    0.1 to 100 Hz; ``model`` ``linear`` (the exact 7-DOF H(iω)), ``nonlinear``
    (the 29-body model linearised at static equilibrium) or ``both``. Returns
    ``f`` (Hz), ``columns`` and ``values`` (one column per CSV column after
    ``f``: magnitude and phase of each channel) as numpy arrays."""
    line, csv = _tbus.frf(
        _veh(vehicle), _str("input", input), _real("speed", speed), _count("points", points), _str("model", model)
    )
    lines = [l for l in csv.splitlines() if l and not l.startswith("#")]
    header = lines[0].split(",")
    data = np.array([[float(x) for x in l.split(",")] for l in lines[1:]])
    return {"summary": line, "f": data[:, 0], "columns": header[1:], "values": data[:, 1:]}


from ._sweep import SweepResult, grid, sweep  # noqa: E402
from ._uncertainty import UncertaintyResult, uncertainty  # noqa: E402
