"""Runs release the GIL; sweeps give the same rows on every executor."""

from __future__ import annotations

import concurrent.futures
import threading

import numpy as np

import tbus
from helpers import assert_same


def test_a_run_releases_the_gil():
    # While one thread is inside a long Rust call, the main thread keeps running
    # Python. With the GIL held it could not run a single iteration until the
    # call returned (the call does not enter the interpreter); 100 iterations is
    # far below what a free main thread does in the ~0.1 s or more of the call.
    started, done = threading.Event(), threading.Event()
    grid = tbus.grid({"speed": [30.0 + i for i in range(40)]})

    def work():
        started.set()
        tbus.sweep(grid)
        done.set()

    th = threading.Thread(target=work)
    th.start()
    started.wait(10)
    n = 0
    while not done.is_set():
        n += 1
    th.join(60)
    assert n > 100, n


def test_threads_run_at_once():
    # Two threads each inside tbus.linear at the same time: each records when it
    # entered and left the Rust call; the intervals overlap only if the GIL is
    # released (with it held, the second call starts after the first returns).
    spans = []
    barrier = threading.Barrier(2)

    def work():
        barrier.wait(10)
        for _ in range(5):
            import time

            t0 = time.perf_counter()
            tbus.linear(t_end=60.0)
            spans.append((t0, time.perf_counter()))

    ths = [threading.Thread(target=work) for _ in range(2)]
    for t in ths:
        t.start()
    for t in ths:
        t.join(120)
    spans.sort()
    overlaps = sum(1 for a, b in zip(spans, spans[1:]) if b[0] < a[1])
    assert overlaps >= 1, spans


def _grid():
    return tbus.grid({"speed": [30.0, 40.0, 50.0, 60.0], "tyre_models.front.damping": [800.0, 1000.0, 1200.0]})


def test_thread_and_process_pools_give_the_local_rows_in_grid_order():
    ref = tbus.sweep(_grid())
    for ex in (concurrent.futures.ThreadPoolExecutor(2), concurrent.futures.ProcessPoolExecutor(2)):
        with ex:
            s = tbus.sweep(_grid(), executor=ex, chunk_size=5)
        assert s.columns == ref.columns
        # Same points, same code, one row each in grid order (helpers.REL; NaN
        # where a decay rate could not be fitted).
        assert_same(s.values, ref.values)
        assert list(s.column("index")) == list(range(12))


def test_a_modified_vehicle_travels_to_worker_processes():
    v = tbus.Vehicle.default().with_params({"tyre_models.rear.damping": 1500.0})
    ref = tbus.sweep(_grid(), vehicle=v, track=tbus.Track.iso8608("B", 60.0, seed=3))
    with concurrent.futures.ProcessPoolExecutor(2) as ex:
        s = tbus.sweep(_grid(), vehicle=v, track=tbus.Track.iso8608("B", 60.0, seed=3), executor=ex)
    assert_same(s.values, ref.values)


def test_grid_is_the_cartesian_product_first_key_outermost():
    g = tbus.grid({"speed": [1, 2], "a": [3, 4, 5]})
    assert g[:4] == [{"speed": 1, "a": 3}, {"speed": 1, "a": 4}, {"speed": 1, "a": 5}, {"speed": 2, "a": 3}]
    assert len(g) == 6
