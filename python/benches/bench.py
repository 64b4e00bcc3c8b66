"""Benchmarks of the Python package against the Rust core, in one run.

1. Python overhead: one `tbus.linear()` (default vehicle, the paper's track,
   40 km/h, 9 s at 1 kHz) against the same Rust work timed inside Rust
   (`_tbus._bench_linear_rust`: scenario, model, stability and road checks,
   response; no Python, no numpy). Rounds alternate between the two so that a
   change of machine load hits both; medians. Goal: ≤ 20 % overhead.
2. A 2000-point linear sweep on a `LocalCluster` of 2 single-threaded worker
   processes against 1 worker (same chunks). Goal: ≥ 1.6×.

    python benches/bench.py [--rounds R] [--points N]

The load average (1 min) is printed before and after: the speed-up of part 2 is
bounded by the idle cores of the machine.
"""

from __future__ import annotations

import argparse
import os
import statistics
import time

import tbus
from tbus import _tbus


def overhead(rounds: int, per_round: int) -> None:
    v, tr = _tbus.Vehicle.default(), _tbus.Track.paper()
    tbus.linear()  # warm: the default vehicle's 7-DOF set is derived once per process
    _tbus._bench_linear_rust(v, tr, 3)
    py, rust = [], []
    for _ in range(rounds):
        for _ in range(per_round):
            t0 = time.perf_counter()
            tbus.linear()
            py.append(time.perf_counter() - t0)
        rust.extend(_tbus._bench_linear_rust(v, tr, per_round))
    mp, mr = statistics.median(py), statistics.median(rust)
    print(f"linear, one call: Python {mp * 1e3:.3f} ms, Rust in-process {mr * 1e3:.3f} ms "
          f"(medians of {len(py)}): overhead {100 * (mp / mr - 1):+.1f} %")


def dask_speedup(points: int, repeats: int) -> None:
    from distributed import Client, LocalCluster

    grid = tbus.grid({"speed": [20.0 + 60.0 * i / (points - 1) for i in range(points)]})
    chunk = max(1, points // 16)
    res = {}
    for n in (1, 2):
        with LocalCluster(n_workers=n, threads_per_worker=1, processes=True, host="127.0.0.1",
                          dashboard_address=None) as cluster, Client(cluster) as client:
            client.wait_for_workers(n, timeout=60)
            tbus.sweep(grid[: 4 * n], executor=client, chunk_size=1)  # warm: imports on every worker
            ts, cpu = [], []
            for _ in range(repeats):
                c0 = client.run(time.process_time)
                t0 = time.perf_counter()
                s = tbus.sweep(grid, executor=client, chunk_size=chunk)
                ts.append(time.perf_counter() - t0)
                c1 = client.run(time.process_time)
                cpu.append(sum(c1[w] - c0[w] for w in c1 if w in c0))
                assert s.status.count("ok") == points
            res[n] = statistics.median(ts)
            # CPU seconds the workers got per wall second: about n on an idle machine;
            # less when other processes hold the cores.
            share = statistics.median(c / t for c, t in zip(cpu, ts))
            print(f"{points}-point linear sweep, {n} worker(s): median {res[n]:.2f} s of {repeats} "
                  f"(chunks of {chunk}); workers' CPU {statistics.median(cpu):.2f} s, "
                  f"{share:.2f} cores busy on average")
    print(f"speed-up 2 workers / 1 worker: {res[1] / res[2]:.2f}×")


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--rounds", type=int, default=10)
    ap.add_argument("--points", type=int, default=2000)
    ap.add_argument("--repeats", type=int, default=3)
    a = ap.parse_args()
    print(f"load average before: {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores")
    overhead(a.rounds, 10)
    dask_speedup(a.points, a.repeats)
    print(f"load average after: {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()
