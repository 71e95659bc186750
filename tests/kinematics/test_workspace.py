"""Workspace maps: a planar 2R by hand (its annulus, its best manipulability), every voxel
against a plain numpy reduction of the same samples (numpy's SVD, not the kernel's Jacobi),
counts that do not depend on the chunking, and a real Dask LocalCluster of 2 workers."""

from __future__ import annotations

import math
import socket
import subprocess
import sys
import time

import numpy as np
import pytest

import kinematics as K
from kinematics import _workspace_kernel
from kinematics.workspace import Workspace, _sampling_box, workspace

L1, L2 = 1.0, 0.5


def planar_2r() -> K.Chain:
    second, tip = np.eye(4), np.eye(4)
    second[0, 3], tip[0, 3] = L1, L2
    return K.Chain.from_transforms([np.eye(4), second, tip], ["revolute", "revolute", "fixed"])


@pytest.fixture(scope="module")
def annulus() -> Workspace:
    return workspace(planar_2r(), 200_000, 0.05)


def test_the_planar_2r_fills_its_annulus_and_nothing_else(annulus):
    """Reached voxels touch the annulus |l1 - l2| ≤ r ≤ l1 + l2 (their centres within half a
    voxel's diagonal of it), and every voxel of the plane wholly inside it is reached."""
    v = annulus.voxel
    centres = annulus.centers
    r = np.hypot(centres[:, 0], centres[:, 1])
    half_diagonal = v * math.sqrt(2) / 2
    assert r.min() >= abs(L1 - L2) - half_diagonal and r.max() <= L1 + L2 + half_diagonal
    assert np.allclose(centres[:, 2], annulus.origin[2] + (np.floor(-annulus.origin[2] / v)
                                                          + 0.5) * v)  # the z = 0 layer
    layer = int(np.floor(-annulus.origin[2] / v))
    i, j = np.meshgrid(np.arange(annulus.counts.shape[0]), np.arange(annulus.counts.shape[1]),
                       indexing="ij")
    cx, cy = annulus.origin[0] + (i + 0.5) * v, annulus.origin[1] + (j + 0.5) * v
    inside = (np.hypot(cx, cy) - half_diagonal >= abs(L1 - L2)) & \
        (np.hypot(cx, cy) + half_diagonal <= L1 + L2)
    assert inside.sum() > 1500
    assert (annulus.counts[:, :, layer][inside] > 0).all()
    assert annulus.counts.sum() == 200_000


def test_the_planar_2r_moves_best_where_its_elbow_is_square(annulus):
    """Translational manipulability |l1 l2 sin q2| is largest, l1·l2, at q2 = ±π/2, i.e. at
    r = √(l1² + l2²); at the annulus's rims (q2 = 0, π) it vanishes."""
    cells = np.argwhere(annulus.counts > 0)
    best = annulus.translational_max[tuple(cells.T)]
    r = np.hypot(*annulus.centers[:, :2].T)
    assert best.max() == pytest.approx(L1 * L2, rel=1e-6)
    assert abs(r[np.argmax(best)] - math.hypot(L1, L2)) <= annulus.voxel
    # each voxel's best is at most l1 l2 sin q2 over the radii its square spans (hand bound)
    half = annulus.voxel * math.sqrt(2) / 2
    square = math.hypot(L1, L2)
    nearest = np.clip(square, np.maximum(r - half, abs(L1 - L2)), np.minimum(r + half, L1 + L2))
    cos_q2 = np.clip((nearest ** 2 - L1 ** 2 - L2 ** 2) / (2 * L1 * L2), -1, 1)
    assert (best <= L1 * L2 * np.sqrt(1 - cos_q2 ** 2) + 1e-9).all()
    rim = r > L1 + L2 - annulus.voxel / 2
    assert best[rim].max() < 0.6 * L1 * L2
    assert annulus.reachability.max() == 1 / 64  # the tool's z axis is always +z: one bin


def _reference(chain: K.Chain, samples: int, voxel: float, seed: int,
               result: Workspace) -> dict[str, np.ndarray]:
    """The grid of the same samples by numpy: poses and Jacobians from the library's batch
    (tested against Pinocchio), measures from numpy's singular values, reduction by
    np.add.at / np.maximum.at."""
    low, high = _sampling_box(chain)
    Q = _workspace_kernel.samples(low, high, seed, 0, samples)
    kin = K.forward_kinematics(chain, Q, jacobian_of="e")
    T, J = kin.pose("e"), kin.jacobian()
    sigma = np.linalg.svd(J, compute_uv=False)
    sigma_t = np.linalg.svd(J[:, 3:, :], compute_uv=False)
    measures = np.stack([np.prod(sigma, axis=-1), np.prod(sigma_t, axis=-1),
                         sigma[:, -1] / sigma[:, 0]])
    cells = np.floor((T[:, :3, 3] - result.origin) / voxel).astype(int)
    shape = result.counts.shape
    flat = np.ravel_multi_index(cells.T, shape)
    counts = np.bincount(flat, minlength=int(np.prod(shape)))
    maxima = np.zeros((3, counts.size))
    for m in range(3):
        np.maximum.at(maxima[m], flat, measures[m])
    return {"counts": counts.reshape(shape), "maxima": maxima.reshape(3, *shape)}


def test_every_voxel_matches_a_numpy_reduction_of_the_same_samples():
    chain = K.get_robot("panda").chain
    result = workspace(chain, 20_000, 0.1, seed=7, chunk=6_000)
    expected = _reference(chain, 20_000, 0.1, 7, result)
    assert np.array_equal(result.counts, expected["counts"])
    for m, name in enumerate(("manipulability_max", "translational_max",
                              "inverse_condition_max")):
        np.testing.assert_allclose(getattr(result, name), expected["maxima"][m],
                                   rtol=1e-7, atol=1e-12, err_msg=name)


@pytest.mark.parametrize("chunk", [1, 999, 5_000, 50_000])
def test_counts_do_not_depend_on_the_chunking(chunk):
    chain = K.get_robot("ur5").chain
    whole = workspace(chain, 5_000, 0.1, seed=3)
    split = workspace(chain, 5_000, 0.1, seed=3, chunk=chunk)
    assert np.array_equal(whole.counts, split.counts)
    assert np.array_equal(whole.manipulability_max, split.manipulability_max)
    assert np.array_equal(whole.reachability, split.reachability)


def test_a_local_dask_cluster_of_two_workers_gives_the_same_counts():
    distributed = pytest.importorskip("distributed")
    chain = K.get_robot("panda").chain
    local = workspace(chain, 30_000, 0.1, seed=11, chunk=7_000)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  host="127.0.0.1", dashboard_address=None) as cluster, \
            distributed.Client(cluster) as client:
        for chunk in (4_000, 30_000):
            reports: list[tuple[int, int]] = []
            remote = workspace(chain, 30_000, 0.1, seed=11, client=client, chunk=chunk,
                               progress=lambda done, total, seen=reports:
                               seen.append((done, total)))
            assert reports[-1] == (30_000, 30_000) and len(reports) == -(-30_000 // chunk)
            assert np.array_equal(remote.counts, local.counts)
            assert np.array_equal(remote.translational_max, local.translational_max)
            assert np.array_equal(remote.inverse_condition_max, local.inverse_condition_max)
            assert np.array_equal(remote.reachability, local.reachability)  # bits or-ed
            np.testing.assert_allclose(remote.manipulability_mean, local.manipulability_mean,
                                       rtol=1e-12)


@pytest.mark.parametrize(("kwargs", "where"), [
    ({"samples": 0, "voxel": 0.1}, "samples"), ({"samples": 10, "voxel": 0.0}, "voxel"),
    ({"samples": 10, "voxel": -1.0}, "voxel"), ({"samples": 10, "voxel": 1e-4}, "voxel"),
    ({"samples": 10, "voxel": 0.1, "chunk": 0}, "chunk"),
    ({"samples": 10, "voxel": 0.1, "frame": 0}, "frame"),
])
def test_bad_arguments_are_argument_errors_at_their_name(kwargs, where):
    with pytest.raises(K.ArgumentError) as info:
        workspace(K.get_robot("panda").chain, **kwargs)
    assert info.value.location == (where,)


def _cli(*args: str, timeout: float = 120) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "kinematics.workspace_cli", *args],
                          capture_output=True, text=True, timeout=timeout, check=False)


@pytest.mark.parametrize("voxel", [5e-324, 1e-300, 0.0081])
def test_a_voxel_too_small_for_the_grid_names_the_smallest_that_fits(voxel):
    """The 2R reaches L1 + L2 = 1.5 m; its cube spans 2 (1.5 + v) in at most 368 voxels a side
    (368³ ≤ 50e6 < 369³): v ≥ 3 / 366 = 0.00820 m, rounded up (the smallest double overflowed
    the count to infinity before)."""
    with pytest.raises(K.ArgumentError, match=r"at least 0\.0082 m") as info:
        K.workspace_grid(planar_2r(), voxel)
    assert info.value.location == ("voxel",)
    assert K.workspace_grid(planar_2r(), 0.0082)[1].tolist() == [368, 368, 368]


def test_the_hdf5_file_reads_back_with_its_metadata(tmp_path):
    from kinematics.workspace_files import GRIDS, read_hdf5, write_hdf5, write_ply
    result = workspace(planar_2r(), 20_000, 0.1, seed=5)
    write_hdf5(result, tmp_path / "map.h5")
    again = read_hdf5(tmp_path / "map.h5")
    for name in GRIDS:
        assert np.array_equal(getattr(again, name), getattr(result, name)), name
    assert (again.voxel, again.samples, again.seed, again.frame) == (0.1, 20_000, 5, "3")
    assert np.array_equal(again.origin, result.origin)
    assert again.chain.frame_names == result.chain.frame_names
    assert np.array_equal(again.chain.zero_transforms, result.chain.zero_transforms)
    points = write_ply(result, tmp_path / "map.ply")
    text = (tmp_path / "map.ply").read_text().splitlines()
    assert text[0] == "ply" and f"element vertex {points}" in text
    assert points == int((result.counts > 0).sum())
    assert len(text) == text.index("end_header") + 1 + points
    with pytest.raises(K.ArgumentError, match="exists"):
        write_hdf5(result, tmp_path / "map.h5")
    write_hdf5(result, tmp_path / "map.h5", force=True)


def test_the_cli_writes_its_files_and_keeps_existing_ones_without_force(tmp_path):
    out = tmp_path / "map.h5"
    run = _cli("--in-process", "--samples", "2e4", "--voxel", "0.1", "--output", str(out))
    assert run.returncode == 0, run.stderr
    assert "20,000 samples of frame 7" in run.stdout and out.exists()
    again = _cli("--in-process", "--samples", "2e4", "--voxel", "0.1", "--output", str(out))
    assert again.returncode == 2 and "--force" in again.stderr


def test_an_unreachable_scheduler_is_a_clear_error_within_10_s_and_nothing_is_written(
        tmp_path):
    with socket.socket() as probe:  # a loopback port with nobody behind it
        probe.bind(("127.0.0.1", 0))
        port = probe.getsockname()[1]
    out = tmp_path / "map.h5"
    start = time.monotonic()
    run = _cli("--scheduler", f"tcp://127.0.0.1:{port}", "--samples", "1e4", "--voxel",
               "0.1", "--output", str(out), timeout=60)
    assert time.monotonic() - start < 20  # 10 s to give up, plus the interpreter's start
    assert run.returncode != 0 and "cannot reach the scheduler" in run.stderr
    assert list(tmp_path.iterdir()) == []


def _png_pixels(data: bytes) -> np.ndarray:
    """Decode the PNGs written here (8-bit RGB, filter 0): the reference is the format."""
    import struct
    import zlib
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    width, height = struct.unpack(">II", data[16:24])
    chunks, at = b"", 8
    while at < len(data):
        length = struct.unpack(">I", data[at:at + 4])[0]
        if data[at + 4:at + 8] == b"IDAT":
            chunks += data[at + 8:at + 8 + length]
        at += 12 + length
    raw = np.frombuffer(zlib.decompress(chunks), dtype=np.uint8).reshape(height, 1 + 3 * width)
    assert (raw[:, 0] == 0).all()
    return raw[:, 1:].reshape(height, width, 3)


def test_the_pictures_show_the_annulus_with_its_hole(annulus, tmp_path):
    import xml.etree.ElementTree as ET

    from kinematics.workspace_pictures import SCALE, write_pictures
    paths = write_pictures(annulus, tmp_path)
    assert sorted(p.name for p in paths) == sorted(
        f"workspace-{view}.{kind}" for view in ("xy", "xz", "yz", "isometric")
        for kind in ("svg", "png"))
    svg = ET.parse(tmp_path / "workspace-xy.svg").getroot()
    rects = svg.findall("{http://www.w3.org/2000/svg}rect")
    assert len(rects) == int((annulus.counts > 0).sum())  # the 2R lies in the slice z = 0
    pixels = _png_pixels((tmp_path / "workspace-xy.png").read_bytes())
    cells = annulus.counts.shape[0]
    assert pixels.shape == (cells * SCALE, cells * SCALE, 3)
    middle = pixels[pixels.shape[0] // 2, pixels.shape[1] // 2]
    assert tuple(middle) == (255, 255, 255)  # the base: r = 0, inside the hole (r < 0.5)
    ring_x = int((0.0 - annulus.origin[0] + 1.0) / annulus.voxel)  # r = 1 on the x axis
    ring_y = cells - 1 - int(-annulus.origin[1] / annulus.voxel)
    assert tuple(pixels[ring_y * SCALE + 1, ring_x * SCALE + 1]) != (255, 255, 255)
    scatter = ET.parse(tmp_path / "workspace-isometric.svg").getroot()
    assert len(scatter.findall("{http://www.w3.org/2000/svg}circle")) == len(rects)
    assert _png_pixels((tmp_path / "workspace-isometric.png").read_bytes()).shape[2] == 3


def test_without_the_condition_number_the_rest_of_the_map_is_the_same():
    chain = K.get_robot("panda").chain
    full = workspace(chain, 5_000, 0.1, seed=4)
    fast = workspace(chain, 5_000, 0.1, seed=4, condition=False)
    assert np.array_equal(full.counts, fast.counts)
    assert np.array_equal(full.manipulability_max, fast.manipulability_max)
    assert fast.inverse_condition_max.max() == 0 < full.inverse_condition_max.max()


@pytest.mark.parametrize("n", [1, 2, 3, 5, 6])
def test_the_extreme_eigenvalues_are_numpys(n):
    """The kernel's smallest and largest symmetric eigenvalues (tridiagonalised, then
    Laguerre's method from Gershgorin bounds) against LAPACK's through numpy: random Gram
    matrices of full rank, of rank n - 2, with a repeated largest eigenvalue, a diagonal one,
    and the identity."""
    rng = np.random.default_rng(n)
    A = rng.normal(size=(n, 7))
    low_rank = rng.normal(size=(n, max(n - 2, 1)))
    Q, _ = np.linalg.qr(rng.normal(size=(n, n)))
    repeated = Q @ np.diag([2.0] * (n - 1) + [0.5])[:n, :n] @ Q.T
    diagonal = np.diag(rng.uniform(0.1, 3.0, size=n))
    for G in (A @ A.T, low_rank @ low_rank.T, repeated, diagonal, np.eye(n)):
        work = np.zeros((6, 6))
        work[:n, :n] = G
        smallest, largest = _workspace_kernel._extreme_eigenvalues(work, n, np.empty((4, 6)))
        expected = np.linalg.eigvalsh(G)
        tolerance = 1e-13 * max(1.0, expected.max())
        assert abs(smallest - expected[0]) <= tolerance, (G, smallest, expected)
        assert abs(largest - expected[-1]) <= tolerance, (G, largest, expected)


def test_the_extreme_eigenvalues_of_the_arms_gram_matrices_are_numpys():
    """The 6 × 6 J Jᵀ of the assignment arm at 1,000 random configurations and 200 with
    q4 = 0, where the smallest eigenvalue comes close to 0 (the starting point that once took
    up to 100 Laguerre steps there), against LAPACK's through numpy."""
    chain = K.assignment_arm().chain
    rng = np.random.default_rng(7)
    Q = rng.uniform(-np.pi, np.pi, (1_200, 7))
    Q[1_000:, 3] = 0.0
    J = K.jacobian(chain, Q)
    for G in np.einsum("nik,njk->nij", J, J):
        expected = np.linalg.eigvalsh(G)
        smallest, largest = _workspace_kernel._extreme_eigenvalues(G.copy(), 6,
                                                                   np.empty((4, 6)))
        tolerance = 1e-13 * expected[-1]
        assert abs(smallest - expected[0]) <= tolerance, (smallest, expected)
        assert abs(largest - expected[-1]) <= tolerance, (largest, expected)


@pytest.mark.parametrize("voxels", [1, 7, 100_001])
def test_each_voxels_record_is_one_cache_line(voxels):
    """A voxel's record (count, sums, maxima, orientation bits) is 64 bytes starting on a
    64-byte boundary: a sample writes one cache line of the grid."""
    from kinematics.workspace import _records

    grid = _records(voxels)
    assert grid.shape == (voxels, _workspace_kernel.RECORD) and grid.strides[0] == 64
    assert grid.ctypes.data % 64 == 0 and not grid.any()
