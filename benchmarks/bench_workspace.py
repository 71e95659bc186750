"""Workspace maps on this machine: the map of the assignment arm per sample, beside the
library's own batch of poses + Jacobian per configuration in the same run (the issue's
target: at most 1.5 ×), and a Dask LocalCluster of 2 single-threaded workers against 1 (the
target: at least 1.5 × faster). Every figure is the best of 3; loopback only.

The cluster's map is larger (10⁷ samples by default: the smallest map the issue names), so
that the tasks' scheduling and the tree reduction of their grids count as they do for a
real map, not as for a test's.

Run: ``python benchmarks/bench_workspace.py [--samples N] [--cluster-samples N]``.
"""

from __future__ import annotations

import argparse
import os
import time

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np
from distributed import Client, LocalCluster

import kinematics as K


def best(function, repeat: int = 3) -> float:
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        function()
        times.append(time.perf_counter() - start)
    return min(times)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--samples", type=int, default=2_000_000)
    parser.add_argument("--cluster-samples", type=int, default=10_000_000)
    parser.add_argument("--voxel", type=float, default=0.05)
    args = parser.parse_args()
    chain = K.assignment_arm().chain
    n = args.samples
    K.workspace(chain, 1_000, args.voxel)  # compiled once
    t_map = best(lambda: K.workspace(chain, n, args.voxel))
    t_fast = best(lambda: K.workspace(chain, n, args.voxel, condition=False))
    size = 200_000
    Q = np.random.default_rng(0).uniform(-np.pi, np.pi, (size, chain.dof))
    out = (np.empty((size, chain.n_links + 1, 4, 4)), np.empty((size, 6, chain.dof)))
    t_batch = best(lambda: K.forward_kinematics(chain, Q, jacobian_of="e", out=out))
    per_sample, per_config = t_map / n * 1e6, t_batch / size * 1e6
    print(f"assignment arm, {n:,} samples, voxel {args.voxel:g} m, in process")
    print(f"  map: {per_sample:.3f} us a sample; batch poses + J (out=): {per_config:.3f} us a "
          f"configuration; ratio {per_sample / per_config:.2f} (target <= 1.5)")
    fast = t_fast / n * 1e6
    print(f"  map without the inverse condition number (condition=False): {fast:.3f} us a "
          f"sample; ratio {fast / per_config:.2f}")
    timings = {}
    for workers in (1, 2):
        with LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                          host="127.0.0.1", dashboard_address=None) as cluster, \
                Client(cluster) as client:
            K.workspace(chain, 1_000, args.voxel, client=client)  # workers compile or load
            big = args.cluster_samples
            timings[workers] = best(lambda client=client, big=big: K.workspace(
                chain, big, args.voxel, client=client, chunk=big // 8))
    print(f"  LocalCluster, {args.cluster_samples:,} samples in 8 tasks: 1 worker "
          f"{timings[1]:.2f} s, 2 workers {timings[2]:.2f} s: "
          f"{timings[1] / timings[2]:.2f} x (target >= 1.5)")


if __name__ == "__main__":
    main()
