"""The Python functions give the command line's numbers (≤ 1e-15 relative; see
helpers.REL) for the same inputs: the same Rust code paths."""

from __future__ import annotations

import numpy as np

import tbus
from helpers import assert_same, numeric, read_csv


def _history(path):
    header, rows = read_csv(path)
    data = numeric(rows, list(range(len(header))))
    return header, data


def test_linear_alone_reproduces_tbus_linear(cli):
    d = cli("linear", "--out", "lin.csv")
    header, data = _history(d / "lin.csv")
    r = tbus.linear()
    assert header == ["t", *r.columns]
    assert_same(r.t, data[:, 0])
    assert_same(r.values, data[:, 1:])
    # The default study's grid: 9 s at 1 kHz on the paper's track at 40 km/h.
    assert len(r) == 9001
    assert_same(r.channel("z"), data[:, header.index("z")])


def test_linear_with_a_vehicle_file_a_speed_and_an_end_time(cli, tmp_path):
    v = tbus.Vehicle.default().with_params({"tyre_models.front.damping": 1500.0})
    (tmp_path / "v.toml").write_text(v.to_toml())
    d = cli("linear", "--vehicle", "v.toml", "--speed", "55", "--t-end", "6", "--sample-rate", "500", "--out", "lin.csv")
    _, data = _history(d / "lin.csv")
    for veh in (v, tbus.Vehicle.from_file(tmp_path / "v.toml")):
        r = tbus.linear(veh, speed=55, t_end=6, sample_rate=500)
        assert_same(r.t, data[:, 0])
        assert_same(r.values, data[:, 1:])


def test_params7_file_and_the_derived_set_agree_with_the_cli(cli, tmp_path):
    p = tbus.Vehicle.default().seven_dof()
    (tmp_path / "p.toml").write_text(p.to_toml())
    d = cli("linear", "--params", "p.toml", "--out", "lin.csv")
    _, data = _history(d / "lin.csv")
    r = tbus.linear(params=tbus.Params7.from_file(tmp_path / "p.toml"))
    assert_same(r.values, data[:, 1:])


def test_excitation_matches_tbus_excitation(cli):
    d = cli("excitation", "--out", "e.csv")
    header, data = _history(d / "e.csv")
    r = tbus.excitation()
    assert header == ["t", *r.columns]
    assert_same(r.values, data[:, 1:])


def test_mbs_matches_tbus_mbs_with_a_linear_variant(cli):
    # The linearised 29-body variant, 3 s (the full nonlinear run takes seconds more
    # and goes through the same function).
    d = cli("mbs", "--variant", "linear", "--t-end", "3", "--out", "m.csv")
    _, data = _history(d / "m.csv")
    r = tbus.mbs(variant="linear", t_end=3)
    assert_same(r.values, data[:, 1:])
    assert r.stats["stats"]["steps"] > 0 and r.stats["method"] == "dopri5"


def test_a_track_file_reads_as_the_cli_reads_it(cli, tmp_path):
    t = tbus.Track.iso8608("B", 100.0, seed=7)
    (tmp_path / "t.toml").write_text(t.to_toml())
    d = cli("linear", "--track", "t.toml", "--out", "lin.csv")
    _, data = _history(d / "lin.csv")
    for tr in (tbus.Track.from_file(tmp_path / "t.toml"), t):
        r = tbus.linear(track=tr)
        assert_same(r.values, data[:, 1:])


def test_a_profile_track_is_flat_before_its_first_sample():
    # A 20 mm plateau on the left track from x = 20 m: nothing moves before the
    # front axle reaches it (t = 20 m / (40/3.6 m/s) = 1.8 s); it does after.
    x = [20.0, 20.5, 21.0, 21.5, 22.0]
    left = [0.0, 0.02, 0.02, 0.02, 0.0]
    r = tbus.linear(track=tbus.Track.from_profile(x, left, [0.0] * 5))
    before = r.t < 1.7
    assert np.all(r.values[before] == 0.0)
    assert np.max(np.abs(r.channel("phi"))) > 0.0


def test_sweep_rows_equal_tbus_sweep(cli):
    speeds = [30.0, 45.0, 60.0]
    damping = [800.0, 1200.0]
    d = cli(
        "sweep", "--models", "linear", "--speeds", "30,45,60",
        "--param", "tyre_models.front.damping=800,1200", "--out", "s.csv",
    )
    header, rows = read_csv(d / "s.csv")
    metric_idx = [header.index(c) for c in tbus._sweep.METRIC_COLUMNS]
    want = numeric(rows, metric_idx)
    s = tbus.sweep(tbus.grid({"speed": speeds, "tyre_models.front.damping": damping}))
    got = np.column_stack([s.column(c) for c in tbus._sweep.METRIC_COLUMNS])
    assert_same(got, want)
    assert s.status == [r.split(",")[header.index("status")] for r in rows]


def test_study_is_the_report_json(cli):
    import json

    d = cli("study", "--out", "out")
    want = json.load(open(d / "out" / "report.json", encoding="utf-8"))
    got = tbus.study()
    assert set(got) == set(want) - {"provenance"}
    for c in ("z", "z1"):
        a, b = got["metrics"][c], want["metrics"][c]
        assert_same([a["linear"]["max_abs"], a["nonlinear"]["max_abs"]],
                    [b["linear"]["max_abs"], b["nonlinear"]["max_abs"]])
    assert [k["holds"] for k in got["conclusions"]] == [k["holds"] for k in want["conclusions"]]


def test_modes_match_tbus_modes_json(tbus_bin):
    import json
    import subprocess

    want = json.loads(subprocess.run([tbus_bin, "modes", "--json"], capture_output=True, text=True, check=True).stdout)
    got = tbus.modes()
    for m in ("linear", "nonlinear"):
        assert_same([x["frequency_hz"] for x in got[m]], [x["frequency_hz"] for x in want[m]])
        assert [x["dominant"] for x in got[m]] == [x["dominant"] for x in want[m]]


def test_mbs_model_file_and_dict_match_tbus_mbs_model(cli):
    import tomllib
    from pathlib import Path

    model = Path(__file__).resolve().parents[2] / "docs" / "mbs-example-model.toml"
    d = cli("mbs", "--model", str(model), "--equilibrium", "--t-end", "2", "--out", "m.csv")
    header, data = _history(d / "m.csv")
    r = tbus.mbs_model(model, equilibrium=True, t_end=2)
    assert header == ["t", *r.columns]
    assert_same(r.values, data[:, 1:])
    spec = tomllib.loads(model.read_text(encoding="utf-8"))
    r2 = tbus.mbs_model(spec, equilibrium=True, t_end=2)
    assert_same(r2.values, data[:, 1:])
    assert r.stats["stats"]["steps"] == r2.stats["stats"]["steps"]


def test_spectral_matches_tbus_spectral(cli, tbus_bin):
    import json
    import subprocess

    d = cli("spectral", "--class", "C", "--speed", "50", "--points", "300", "--out", "s.csv")
    r = subprocess.run(
        [tbus_bin, "spectral", "--class", "C", "--speed", "50", "--points", "300", "--json", "--out", "s2.csv"],
        cwd=d, capture_output=True, text=True, check=True,
    )
    want = json.loads(r.stdout)
    header, data = _history(d / "s.csv")
    got = tbus.spectral("C", speed=50, points=300)
    assert header == ["f", "road", *got["columns"]]
    assert_same(got["f"], data[:, 0])
    assert_same(got["psd"], data[:, 2:])
    assert [c["name"] for c in got["channels"]] == [c["name"] for c in want["channels"]]
    assert_same([c["rms"] for c in got["channels"]], [c["rms"] for c in want["channels"]])
