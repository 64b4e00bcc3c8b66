"""SciPy baseline for linear7's response (see export_lsim.rs): the same system as a
state-space model, x = [q, q'], inputs u = [h_1..h_6, h'_1..h'_6] sampled at 1 kHz,
solved by scipy.signal.lsim (which interpolates u linearly between samples).
Prints lsim's median wall time over repeated runs and its error against linear7's
exact response, per coordinate, relative to that coordinate's peak."""
import json
import sys
import time

import numpy as np
from scipy import signal

d = json.load(open(sys.argv[1]))
M, B, K = (np.array(d[k]) for k in ("m", "b", "k"))
gk, gb = np.array(d["gk"]), np.array(d["gb"])  # tyres x 7
t = np.array(d["t"])
u = np.hstack([np.array(d["h"]).T, np.array(d["hd"]).T])  # samples x 12
q_exact = np.array(d["q"])
Minv = np.linalg.inv(M)
n, nw = 7, gk.shape[0]
A = np.block([[np.zeros((n, n)), np.eye(n)], [-Minv @ K, -Minv @ B]])
Bin = np.vstack([np.zeros((n, 2 * nw)), Minv @ np.hstack([gk.T, gb.T])])
C = np.hstack([np.eye(n), np.zeros((n, n))])
D = np.zeros((n, 2 * nw))
sys_ss = signal.StateSpace(A, Bin, C, D)
times = []
for _ in range(int(sys.argv[2]) if len(sys.argv) > 2 else 15):
    t0 = time.perf_counter()
    _, y, _ = signal.lsim(sys_ss, u, t)
    times.append(time.perf_counter() - t0)
err = np.max(np.abs(y - q_exact), axis=0) / np.max(np.abs(q_exact), axis=0)
names = ["phi", "theta", "z", "z1", "z2", "z3", "phi3"]
print(f"lsim median {np.median(times) * 1e3:.2f} ms (min {min(times) * 1e3:.2f}) over {len(times)} runs")
print("lsim error / peak: " + ", ".join(f"{k} {e:.1e}" for k, e in zip(names, err)))
