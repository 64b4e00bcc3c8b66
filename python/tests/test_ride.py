"""The ride and frequency-domain functions: ISO 2631-1 comfort, wheel loads and
Welch PSD against closed forms, and `tbus.frf` against the `tbus frf` command."""

from __future__ import annotations

import math

import numpy as np
import pytest

import tbus
from helpers import assert_same, numeric, read_csv


def _sine(f0: float, amp: float, fs: float = 1000.0, seconds: float = 20.0):
    t = np.arange(int(seconds * fs)) / fs
    return t, amp * np.sin(2 * math.pi * f0 * t)


def test_comfort_of_a_sine_is_its_rms_times_the_tabulated_weighting_factor():
    # ISO 2631-1 Table 3: Wk = 0.482 at 1 Hz and 1.039 at 5 Hz (factors × 1000).
    # The table rounds to three digits: 0.5 % covers it (the weighting itself is
    # exact in the frequency domain; a whole number of periods, so no leakage).
    for f0, wk in ((1.0, 0.482), (5.0, 1.039)):
        _, a = _sine(f0, 1.0)
        c = tbus.comfort(a, 1000.0, "Wk")
        want = wk / math.sqrt(2.0)
        assert abs(c["a_w"] - want) <= 5e-3 * want, (f0, c["a_w"], want)
        # The weighted record starts with the filter's transient, so its peak is
        # above the steady sine's √2·a_w; it cannot be below it.
        assert c["crest_factor"] >= math.sqrt(2.0) * (1 - 1e-3)
        assert c["categories"], "a comfort category"


def test_wheel_loads_of_a_constant_plus_sine_give_the_closed_form_dlc():
    # F = F0 + A sin: σ = A/√2 over whole periods, DLC = σ / F0; never off the road.
    fs, f0 = 1000.0, 2.0
    t, s = _sine(f0, 1.0, fs, 10.0)
    static, amp = 30000.0, 4000.0
    w = tbus.wheel_loads(static + amp * s, fs, static)
    want = amp / math.sqrt(2.0) / static
    # Whole periods: the sample σ equals A/√2 to rounding (1e-9 relative).
    assert abs(w["dlc"] - want) <= 1e-9 * want
    assert abs(w["min"] - (static - amp)) < 1e-6 * static
    assert w["lift_offs"] == 0 and w["time_off_road"] == 0.0


def test_psd_of_a_sine_integrates_to_its_mean_square():
    # Parseval: ∫ S df = A²/2 for a sine; the Hann window spreads the line over a
    # few bins but keeps its power (mean removed, whole periods): 1 % bound.
    _, x = _sine(12.5, 0.3)
    p = tbus.psd(x, 1000.0)
    df = p["f"][1] - p["f"][0]
    power = float(np.sum(p["psd"]) * df)
    assert abs(power - 0.3**2 / 2) <= 1e-2 * 0.3**2 / 2
    assert p["window"].lower().startswith("hann")
    peak = p["f"][int(np.argmax(p["psd"]))]
    assert abs(peak - 12.5) <= p["resolution_hz"]


def test_frf_matches_tbus_frf(cli):
    d = cli("frf", "--input", "anti-phase", "--speed", "50", "--points", "120", "--model", "both", "--out", "h.csv")
    header, rows = read_csv(d / "h.csv")
    data = numeric(rows, list(range(len(header))))
    got = tbus.frf(input="anti-phase", speed=50, points=120, model="both")
    assert header == ["f", *got["columns"]]
    assert_same(got["f"], data[:, 0])
    assert_same(got["values"], data[:, 1:])


@pytest.mark.parametrize(
    "call, field",
    [
        (lambda: tbus.comfort([0.0, float("nan")] * 600, 1000.0), "a"),
        (lambda: tbus.comfort(np.zeros(2000), 1000.0, "Wx"), "weighting"),
        (lambda: tbus.comfort(np.zeros((2, 2)), 1000.0), "a"),
        (lambda: tbus.wheel_loads(np.ones(100), 100.0, -1.0), "force"),
        (lambda: tbus.psd(np.zeros(10), 100.0, 64), "x"),
        (lambda: tbus.psd(np.zeros(100), 100.0, -3), "segment"),
        (lambda: tbus.frf(model="quarter"), "model"),
        (lambda: tbus.frf(points=True), "points"),
    ],
)
def test_bad_input_names_the_field(call, field):
    with pytest.raises(tbus.InputError) as e:
        call()
    assert e.value.field == field, (e.value.field, str(e.value))
