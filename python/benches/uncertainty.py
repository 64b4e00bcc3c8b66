"""tbus.uncertainty on a Dask LocalCluster of 1 and of 2 worker processes (one
thread each): the wall time of the same small study and their ratio.

    python benches/uncertainty.py [SAMPLES]   # default 8 vehicles of both models

The two runs give the same report (checked); the ratio is the speed-up of the
second worker (ideal 2 on 2 idle cores; less when other work shares the cores).
"""

from __future__ import annotations

import os
import sys
import time

import tbus
from distributed import Client, LocalCluster


def timed(n_workers: int, samples: int):
    with LocalCluster(
        n_workers=n_workers, threads_per_worker=1, processes=True, host="127.0.0.1", dashboard_address=None
    ) as cluster, Client(cluster) as client:
        client.wait_for_workers(n_workers, timeout=60)
        # Warm-up: each worker imports tbus and builds the default vehicle once.
        client.run(lambda: tbus.Vehicle.default())
        t0 = time.perf_counter()
        r = tbus.uncertainty(samples=samples, seed=17, control_factor=10, executor=client)
        return time.perf_counter() - t0, r


def main() -> None:
    samples = int(sys.argv[1]) if len(sys.argv) > 1 else 8
    t1, r1 = timed(1, samples)
    t2, r2 = timed(2, samples)
    strip = lambda r: {k: v for k, v in r.report.items() if k != "timing"}
    assert strip(r1) == strip(r2), "1 and 2 workers gave different reports"
    print(f"{samples} vehicles of both models + {r1.report['control_samples']} linear control vehicles")
    print(f"1 worker:  {t1:.1f} s")
    print(f"2 workers: {t2:.1f} s")
    print(f"ratio 1/2 workers: {t1 / t2:.2f}")
    print(f"load average (1, 5, 15 min): {os.getloadavg()} on {os.cpu_count()} cores")


if __name__ == "__main__":
    main()
