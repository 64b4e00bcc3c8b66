"""tbus.uncertainty: the same report as `tbus uncertainty` for the same seed and
size, on this process's threads, a thread pool and a Dask LocalCluster of 2 worker
processes; bad input raising InputError with the field."""

from __future__ import annotations

import concurrent.futures
import json

import pytest

import tbus


def _strip(report: dict) -> dict:
    """The report without what legitimately differs between runs: the wall-clock
    times and the command line's provenance."""
    r = dict(report)
    r.pop("timing", None)
    r.pop("provenance", None)
    return r


def _md(text: str) -> str:
    """report.md up to its cost section (timing)."""
    return text.split("\n## Cost")[0]


def _rows(path) -> list[str]:
    return [l for l in open(path, encoding="utf-8").read().splitlines() if not l.startswith("#")]


# 4 vehicles of both models (plus 8 linear control vehicles): small enough for the
# verify step (about 10 s of one core), large enough that every conclusion is
# decided and the control variate has its three pairs.
ARGS = dict(samples=4, seed=5, control_factor=2)


@pytest.fixture(scope="module")
def cli_report(cli):
    d = cli("uncertainty", "--samples", "4", "--seed", "5", "--control-factor", "2", "--out", "u")
    return d / "u"


@pytest.fixture(scope="module")
def cli(tbus_bin, tmp_path_factory):
    import subprocess

    tmp = tmp_path_factory.mktemp("unc-cli")

    def run(*args: str):
        r = subprocess.run([tbus_bin, *args], cwd=tmp, capture_output=True, text=True, timeout=600)
        assert r.returncode == 0, r.stderr
        return tmp

    return run


@pytest.fixture(scope="module")
def client():
    distributed = pytest.importorskip("distributed")
    cluster = distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1", dashboard_address=None, timeout=60
    )
    c = distributed.Client(cluster, timeout=60)
    c.wait_for_workers(2, timeout=60)
    yield c
    c.close(timeout=30)
    cluster.close(timeout=30)


def test_dask_gives_the_report_of_the_command_line(cli_report, client, tmp_path):
    # Deterministic: the same design and the same Rust code per vehicle and for the
    # aggregation, so the reports are equal exactly (every float the same bits:
    # the outcomes travel as Python floats, the JSON is written by the same code).
    r = tbus.uncertainty(**ARGS, executor=client, chunk_size=1, out=tmp_path / "u")
    ref = json.load(open(cli_report / "report.json", encoding="utf-8"))
    assert _strip(r.report) == _strip(ref)
    assert _md(r.markdown) == _md(open(cli_report / "report.md", encoding="utf-8").read())
    assert _rows(tmp_path / "u" / "samples.csv") == _rows(cli_report / "samples.csv")
    assert r.report["runs"] == 4 and r.report["control_samples"] == 8
    assert r.report["timing"]["threads"] == 2.0
    for c in r.report["conclusions"]:
        assert c["decided"] + c["undetermined"] == 4 - len(r.report["failed"])


def test_a_linear_study_on_a_thread_pool_equals_the_local_one():
    a = tbus.uncertainty(samples=16, seed=2, models="linear")
    with concurrent.futures.ThreadPoolExecutor(2) as ex:
        b = tbus.uncertainty(samples=16, seed=2, models="linear", executor=ex, chunk_size=3)
    assert _strip(a.report) == _strip(b.report)
    assert a.report["control_samples"] == 0  # no control without the 29-body model
    assert len(a.parameters) == len(a.report["parameters"])


def test_bad_input_raises_input_error_with_the_field():
    for kwargs, field in [
        (dict(models="nonlinear"), "models"),
        (dict(sampling="grid"), "sampling"),
        (dict(samples=0), "samples"),
        (dict(bootstrap=3, models="linear"), "bootstrap"),
        (dict(executor=object(), models="linear"), "executor"),
        (dict(sobol_indices=1), "sobol_indices"),
    ]:
        with pytest.raises(tbus.InputError) as e:
            tbus.uncertainty(**kwargs)
        assert e.value.field == field, (kwargs, e.value.field, str(e.value))
