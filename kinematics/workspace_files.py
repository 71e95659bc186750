"""Workspace maps on disk: the grid and its metadata as HDF5 (h5py), the reached voxels as a
PLY point cloud. A file is written beside its final name and renamed into place, so that a
run that fails leaves nothing half written; an existing file is kept unless ``force``."""

from __future__ import annotations

import json
import os
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

import numpy as np

from .exceptions import ArgumentError
from .formats import chain_from_dict, chain_to_dict
from .workspace import Workspace

__all__ = ["read_hdf5", "write_hdf5", "write_ply"]

GRIDS = ("counts", "manipulability_max", "manipulability_mean", "translational_max",
         "translational_mean", "inverse_condition_max", "inverse_condition_mean",
         "reachability")


@contextmanager
def _replacing(path: Path, force: bool) -> Iterator[Path]:
    """A temporary path beside ``path``, renamed to it when the block succeeds."""
    if path.exists() and not force:
        raise ArgumentError(f"output: {path} exists; pass force (--force) to replace it",
                            location=("output",))
    handle, temporary = tempfile.mkstemp(prefix=f".{path.name}.", dir=path.parent)
    os.close(handle)
    try:
        yield Path(temporary)
        os.replace(temporary, path)
    finally:
        Path(temporary).unlink(missing_ok=True)


def write_hdf5(result: Workspace, path: str | Path, *, force: bool = False) -> None:
    """The grids (datasets, gzip) and the metadata (attributes: chain as JSON, frame, voxel
    in metres, origin, samples, seed) to an HDF5 file."""
    import h5py

    with _replacing(Path(path), force) as temporary, h5py.File(temporary, "w") as out:
        for name in GRIDS:
            out.create_dataset(name, data=getattr(result, name), compression="gzip")
        out.attrs.update({"chain": json.dumps(chain_to_dict(result.chain)),
                          "frame": result.frame, "voxel": result.voxel,
                          "origin": result.origin, "samples": result.samples,
                          "seed": result.seed, "format": "kinematics-workspace/1"})


def read_hdf5(path: str | Path) -> Workspace:
    """A map written by :func:`write_hdf5`."""
    import h5py

    with h5py.File(path, "r") as data:
        attrs = data.attrs
        return Workspace(
            origin=np.asarray(attrs["origin"], dtype=np.float64), voxel=float(attrs["voxel"]),
            samples=int(attrs["samples"]), seed=int(attrs["seed"]), frame=str(attrs["frame"]),
            chain=chain_from_dict(json.loads(attrs["chain"])),
            **{name: np.asarray(data[name]) for name in GRIDS})


def write_ply(result: Workspace, path: str | Path, *, force: bool = False) -> int:
    """The centres of the reached voxels (metres) as an ASCII PLY point cloud, with each
    voxel's count, largest manipulability and reachability as properties; returns the number
    of points."""
    cells = tuple(np.argwhere(result.counts > 0).T)
    centres = result.centers
    rows = np.column_stack([centres, result.counts[cells], result.manipulability_max[cells],
                            result.reachability[cells]])
    header = ("ply\nformat ascii 1.0\ncomment kinematics workspace map of frame "
              f"{result.frame}, voxel {result.voxel:g} m, {result.samples} samples\n"
              f"element vertex {len(rows)}\nproperty float x\nproperty float y\n"
              "property float z\nproperty int count\nproperty float manipulability\n"
              "property float reachability\nend_header\n")
    with _replacing(Path(path), force) as temporary, open(temporary, "w") as out:
        out.write(header)
        np.savetxt(out, rows, fmt=["%.6g", "%.6g", "%.6g", "%d", "%.6g", "%.6g"])
    return len(rows)
