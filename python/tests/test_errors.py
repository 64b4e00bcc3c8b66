"""Bad input raises tbus.InputError with the field named; a failed run raises
tbus.SolverError; neither crashes the interpreter."""

from __future__ import annotations

import concurrent.futures

import pytest

import tbus


@pytest.mark.parametrize(
    "call, field",
    [
        (lambda: tbus.linear(speed="fast"), "speed"),
        (lambda: tbus.linear(speed=float("nan")), "speed"),
        (lambda: tbus.linear(speed=True), "speed"),
        (lambda: tbus.linear(speed=500.0), "speed"),  # range checked by the Rust side
        (lambda: tbus.linear(sample_rate=5.0), "sample_rate"),
        (lambda: tbus.linear(t_end=float("inf")), "t_end"),
        (lambda: tbus.linear(t_end=-1.0), "t_end"),
        (lambda: tbus.linear(vehicle="skoda"), "vehicle"),
        (lambda: tbus.linear(track=3), "track"),
        (lambda: tbus.mbs(method="rk4", t_end=1), "method"),
        (lambda: tbus.mbs(variant="stiff", t_end=1), "variant"),
        (lambda: tbus.mbs(rtol=1.0, t_end=1), "rtol"),
        (lambda: tbus.Vehicle.from_file("no/such/vehicle.toml"), "path"),
        (lambda: tbus.Params7.from_file(42), "path"),
        (lambda: tbus.Track.from_file("no-such-track.toml"), "path"),
        (lambda: tbus.Track.iso8608("Z", 100.0), "cls"),
        (lambda: tbus.Track.iso8608("C", float("nan")), "length"),
        (lambda: tbus.Track.from_profile([0, 1], [0, float("nan")], [0, 0]), "left"),
        (lambda: tbus.Track.from_profile([0, 1, 1], [0, 0, 0], [0, 0, 0]), "left"),
        (lambda: tbus.Vehicle.default().with_params({"bodies.car_body.nope": 1.0}), "bodies.car_body.nope"),
        (lambda: tbus.Vehicle.default().with_params({"bodies.car_body.mass": "heavy"}), "bodies.car_body.mass"),
        (lambda: tbus.Vehicle.default().with_params({"bodies.car_body.mass": float("nan")}), "bodies.car_body.mass"),
        (lambda: tbus.Vehicle.default().with_params({"name": 1.0}), "name"),
        (lambda: tbus.Vehicle.default().with_params([1, 2]), "params"),
        (lambda: tbus.sweep([{"speed": 40, "tyre_models.front.dumping": 1.0}]), "tyre_models.front.dumping"),
        (lambda: tbus.sweep([{"speed": "x"}]), "grid[0].speed"),
        (lambda: tbus.sweep([{"mass": 1.0}]), "grid[0].speed"),
        (lambda: tbus.sweep("speed=40"), "grid"),
        (lambda: tbus.sweep([{"speed": 40}], executor=object()), "executor"),
        (lambda: tbus.sweep([{"speed": 40}], models="both-ish"), "models"),
        (lambda: tbus.linear().channel("zz"), "name"),
        (lambda: tbus.spectral("Q"), "cls"),
        (lambda: tbus.spectral("C", n_min=3.0), "n_min"),
        (lambda: tbus.spectral(3), "cls"),
    ],
)
def test_bad_input_names_its_field(call, field):
    with pytest.raises(tbus.InputError) as e:
        call()
    assert e.value.field == field, (e.value.field, str(e.value))
    assert "\n" not in str(e.value)
    # An InputError is a ValueError, for code that catches those.
    assert isinstance(e.value, ValueError)


def test_an_invalid_data_set_names_the_path_that_made_it_invalid():
    # 8000 kg breaks the data set's check against the kerb mass.
    with pytest.raises(tbus.InputError) as e:
        tbus.Vehicle.default().with_params({"bodies.car_body.mass": 8000.0})
    assert e.value.field == "bodies.car_body.mass"
    assert "kerb_mass" in str(e.value)


def test_a_run_that_fails_raises_solver_error():
    # A road that is not flat under the tyres at t = 0: the linear response refuses.
    t = tbus.Track.iso8608("C", 100.0, seed=1, x0=-5.0)
    with pytest.raises(tbus.SolverError) as e:
        tbus.linear(track=t)
    assert "linear 7-DOF response" in e.value.field


def test_a_failing_point_is_a_row_not_an_exception():
    s = tbus.sweep(tbus.grid({"speed": [40.0], "bodies.car_body.mass": [8000.0, 8252.0]}))
    assert s.status == ["error", "ok"]
    assert "kerb_mass" in s.messages[0] and s.messages[1] == ""


def test_a_thread_pool_is_an_executor_and_a_string_is_not():
    with concurrent.futures.ThreadPoolExecutor(2) as ex:
        s = tbus.sweep([{"speed": 40.0}], executor=ex)
    assert s.status == ["ok"]
    with pytest.raises(tbus.InputError):
        tbus.sweep([{"speed": 40.0}], executor="dask")
