#!/usr/bin/env python3
"""Correspondence cost per DP cell: hstmm's DTW (criterion bench `correspondence`) beside
dtaidistance's C implementation on the same data, in the same run.

    pip install dtaidistance numpy
    python3 benches/compare_dtaidistance.py

Writes the trajectories (random walks, 1000 x 1100 and 4000 x 4400 samples, 3-D and 60-D) to
target/dtw-data, times dtaidistance.dtw_ndim.warping_path(..., use_c=True) (median of 7 runs,
3 at the larger size), runs `cargo bench --bench correspondence` on the same files and prints
ns per cell and the ratio, all in one run on one machine.
"""
import json
import os
import statistics
import struct
import subprocess
import sys
import time

import numpy as np
from dtaidistance import dtw_ndim

root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
data_dir = os.path.join(root, "target", "dtw-data")
os.makedirs(data_dir, exist_ok=True)
rng = np.random.default_rng(7)
sizes = [(1000, 1100, 7), (4000, 4400, 3)]
results = {}
for n, m, runs in sizes:
    for dims in (3, 60):
        a = np.cumsum(rng.uniform(-0.5, 0.5, size=(n, dims)), axis=0)
        b = np.cumsum(rng.uniform(-0.5, 0.5, size=(m, dims)), axis=0)
        with open(os.path.join(data_dir, f"dtw_{n}x{m}_{dims}d.bin"), "wb") as f:
            f.write(struct.pack("<3d", n, m, dims))
            f.write(a.astype("<f8").tobytes())
            f.write(b.astype("<f8").tobytes())
        times = []
        for _ in range(runs):
            t = time.perf_counter()
            dtw_ndim.warping_path(a, b, use_c=True)
            times.append(time.perf_counter() - t)
        results[(n, m, dims)] = statistics.median(times) / (n * m) * 1e9

env = dict(os.environ, HSTMM_DTW_DATA=data_dir)
subprocess.run(["cargo", "bench", "--bench", "correspondence"], cwd=root, env=env, check=True,
               stdout=sys.stderr)
print(f"{'size':>11} {'dims':>5} {'dtaidistance ns/cell':>22} {'hstmm ns/cell':>15} {'speed-up':>9}")
for n, m, _ in sizes:
    for dims in (3, 60):
        path = os.path.join(root, "target", "criterion", f"dtw_{n}x{m}", f"{dims}d", "new",
                            "estimates.json")
        with open(path) as f:
            ours = json.load(f)["median"]["point_estimate"] / (n * m)
        theirs = results[(n, m, dims)]
        print(f"{n:>5}x{m:<5} {dims:>5} {theirs:>22.2f} {ours:>15.2f} {theirs / ours:>8.2f}x")
