"""``kinematics-workspace``: a workspace and manipulability map, on a Dask cluster.

By default a local cluster of one single-threaded worker per core is started (and stopped);
``--scheduler tcp://host:8786`` uses an existing one; ``--in-process`` runs without Dask.
The map goes to ``--output`` (HDF5) and/or ``--ply`` (a point cloud); a file that exists is
kept unless ``--force``. Exit status 2 names a bad argument or an unreachable scheduler.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from pathlib import Path
from typing import Any

from .chain import Chain
from .exceptions import KinematicsError
from .robots import get_robot
from .workspace import Workspace, workspace

SCHEDULER_TIMEOUT = 10.0
"""Seconds to reach a scheduler before giving up."""


def _count(text: str) -> int:
    """``1e8`` or ``100000000``: a whole number of samples."""
    value = float(text)
    if not value.is_integer():
        raise argparse.ArgumentTypeError(f"not a whole number: {text}")
    return int(value)


def _chain(args: argparse.Namespace) -> Chain:
    if args.chain is None:
        return get_robot(args.robot).chain
    path = Path(args.chain)
    text = path.read_text()
    if path.suffix == ".urdf":
        from .urdf import chain_from_urdf
        return chain_from_urdf(text)
    if path.suffix == ".xml":
        from .mjcf import chain_from_mjcf
        return chain_from_mjcf(text)
    import json

    from .formats import chain_from_dict
    return chain_from_dict(json.loads(text))


@contextmanager
def _client(args: argparse.Namespace) -> Iterator[Any]:
    """None (in process), a client of ``--scheduler``, or of a local cluster."""
    if args.in_process:
        yield None
        return
    from distributed import Client, LocalCluster

    if args.scheduler:
        try:
            client = Client(args.scheduler, timeout=SCHEDULER_TIMEOUT)  # type: ignore[no-untyped-call]
        except (OSError, TimeoutError) as exc:
            raise SystemExit(f"kinematics-workspace: cannot reach the scheduler "
                             f"{args.scheduler} within {SCHEDULER_TIMEOUT:g} s: {exc}") from None
        with client:
            yield client
        return
    workers = args.workers or os.cpu_count() or 1
    cluster = LocalCluster(n_workers=workers, threads_per_worker=1,  # type: ignore[no-untyped-call]
                           processes=True, dashboard_address=None)
    with cluster, Client(cluster) as client:  # type: ignore[no-untyped-call]
        yield client


def _progress(done: int, total: int) -> None:
    print(f"\r{done:,} / {total:,} samples", end="" if done < total else "\n",
          file=sys.stderr, flush=True)


def main(argv: Sequence[str] | None = None) -> None:
    parser = argparse.ArgumentParser(prog="kinematics-workspace", description=__doc__)
    parser.add_argument("--robot", default="assignment2", help="a built-in robot")
    parser.add_argument("--chain", help="a chain file instead: course JSON, .urdf or .xml")
    parser.add_argument("--frame", default="e", help="the frame mapped (default: the last)")
    parser.add_argument("--samples", type=_count, default=1_000_000, help="e.g. 1e8")
    parser.add_argument("--voxel", type=float, default=0.02, help="voxel side, metres")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--chunk", type=_count, default=None, help="samples per task")
    parser.add_argument("--scheduler", help="a Dask scheduler, e.g. tcp://host:8786")
    parser.add_argument("--workers", type=int, default=0,
                        help="local cluster workers (default: one per core)")
    parser.add_argument("--in-process", action="store_true", help="no Dask: this process")
    parser.add_argument("--no-condition", action="store_true",
                        help="skip the inverse condition number (a quarter of the time)")
    parser.add_argument("--output", help="HDF5 file of the grid and its metadata")
    parser.add_argument("--ply", help="PLY point cloud of the reached voxels")
    parser.add_argument("--pictures", help="a folder for the slices and the isometric view "
                        "(SVG and PNG)")
    parser.add_argument("--force", action="store_true", help="replace existing files")
    args = parser.parse_args(argv)
    for path in (args.output, args.ply):
        if path and Path(path).exists() and not args.force:
            parser.exit(2, f"kinematics-workspace: {path} exists; --force replaces it\n")
    try:
        chain = _chain(args)
        start = time.perf_counter()
        with _client(args) as client:
            if client is not None:
                print(f"dask scheduler {client.scheduler.address}",
                      file=sys.stderr)
            result = workspace(chain, args.samples, args.voxel, frame=args.frame,
                               seed=args.seed, client=client, chunk=args.chunk,
                               progress=_progress, condition=not args.no_condition)
        seconds = time.perf_counter() - start
        _save(result, args)
    except (KinematicsError, OSError) as exc:
        parser.exit(2, f"kinematics-workspace: {exc}\n")
    print(_summary(result, seconds))


def _save(result: Workspace, args: argparse.Namespace) -> None:
    from .workspace_files import write_hdf5, write_ply

    if args.output:
        write_hdf5(result, args.output, force=args.force)
    if args.ply:
        write_ply(result, args.ply, force=args.force)
    if args.pictures:
        from .workspace_pictures import write_pictures
        for path in write_pictures(result, args.pictures):
            print(f"wrote {path}", file=sys.stderr)


def _summary(result: Workspace, seconds: float) -> str:
    reached = int((result.counts > 0).sum())
    return (f"{result.samples:,} samples of frame {result.frame} in {seconds:.1f} s "
            f"({seconds / result.samples * 1e6:.2f} us a sample): {reached:,} voxels of "
            f"{result.voxel:g} m reached ({reached * result.voxel ** 3:.3g} m³); largest "
            f"manipulability {result.manipulability_max.max():.4g}, translational "
            f"{result.translational_max.max():.4g}")


if __name__ == "__main__":
    main()
