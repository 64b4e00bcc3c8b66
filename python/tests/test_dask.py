"""tbus.sweep on a Dask LocalCluster: 2 worker processes on 127.0.0.1, started and
stopped here with timeouts; a worker killed mid-sweep."""

from __future__ import annotations

import os
import signal
import threading
import time

import numpy as np
import pytest

import tbus
from helpers import assert_same

distributed = pytest.importorskip("distributed")


@pytest.fixture(scope="module")
def client():
    cluster = distributed.LocalCluster(
        n_workers=2,
        threads_per_worker=1,
        processes=True,
        host="127.0.0.1",
        dashboard_address=None,
        timeout=60,
    )
    c = distributed.Client(cluster, timeout=60)
    c.wait_for_workers(2, timeout=60)
    yield c
    c.close(timeout=30)
    cluster.close(timeout=30)


def _grid(n):
    return tbus.grid({"speed": list(np.linspace(20.0, 80.0, n)), "tyre_models.front.damping": [900.0, 1100.0]})


def test_a_dask_sweep_equals_the_local_one(client):
    g = _grid(10)
    ref = tbus.sweep(g)
    s = tbus.sweep(g, executor=client, chunk_size=3)
    assert_same(s.values, ref.values)
    assert s.status == ["ok"] * 20


def test_failing_points_come_back_as_rows(client):
    g = tbus.grid({"speed": [40.0, 50.0], "bodies.car_body.mass": [8000.0, 8252.0]})
    s = tbus.sweep(g, executor=client, chunk_size=1)
    assert s.status == ["error", "ok", "error", "ok"]


def test_a_worker_killed_mid_sweep_leaves_the_result_complete_and_correct(client):
    g = _grid(60)  # 120 points in 24 chunks of 5
    ref = tbus.sweep(g)
    out = {}

    def run():
        out["s"] = tbus.sweep(g, executor=client, chunk_size=5)

    th = threading.Thread(target=run)
    th.start()
    # Wait until a worker is running a chunk, then kill that worker's process.
    deadline = time.monotonic() + 60
    victim = None
    while victim is None and time.monotonic() < deadline and th.is_alive():
        busy = [w for w, tasks in client.processing().items() if tasks]
        if busy:
            victim = busy[0]
        else:
            time.sleep(0.01)
    assert victim is not None, "no worker got a chunk within 60 s"
    pid = client.run(os.getpid, workers=[victim])[victim]
    os.kill(pid, signal.SIGKILL)
    th.join(240)
    assert not th.is_alive(), "the sweep did not finish within 240 s"
    s = out["s"]
    # Dask reran the killed worker's chunks (the nanny restarts the worker): every
    # row is there, ok, and equal to the local sweep's.
    assert s.status == ["ok"] * len(ref)
    assert_same(s.values, ref.values)
    client.wait_for_workers(2, timeout=60)
    # The killed process is gone: no worker runs under its pid any more.
    assert pid not in client.run(os.getpid).values()
