"""Pictures of a workspace map, with no plotting library: three orthographic slices through
the base (the XY, XZ and YZ planes: each voxel's largest manipulability) and an isometric
scatter of the voxels reached, coloured by manipulability, each as SVG and as PNG (written by
zlib, one pixel block a voxel)."""

from __future__ import annotations

import struct
import zlib
from pathlib import Path

import numpy as np

from .workspace import Workspace

__all__ = ["PLANES", "colours", "png", "slice_of", "write_pictures"]

PLANES = {"xy": (0, 1, 2), "xz": (0, 2, 1), "yz": (1, 2, 0)}
"""A slice's two axes across, and the axis it cuts (at the base's origin)."""
BACKGROUND = (255, 255, 255)
SCALE = 4
"""Pixels a voxel takes in a PNG slice, each way."""
SCATTER_SIZE = 600
"""The isometric PNG's side, pixels."""


def colours(values: np.ndarray) -> np.ndarray:
    """``(..., 3)`` uint8 RGB from blue (0) through green to red (the largest value)."""
    top = float(values.max()) if values.size and values.max() > 0 else 1.0
    t = np.clip(values / top, 0.0, 1.0)
    red = np.clip(2 * t - 0.5, 0, 1)
    green = 1 - np.abs(2 * t - 1)
    blue = np.clip(1.5 - 2 * t, 0, 1)
    rgb: np.ndarray = (np.stack([red, green, blue], axis=-1) * 255).round().astype(np.uint8)
    return rgb


def png(image: np.ndarray) -> bytes:
    """An RGB image ``(height, width, 3)`` uint8 as PNG bytes (8-bit truecolour, no filter)."""
    height, width, _ = image.shape
    raw = b"".join(b"\x00" + image[row].tobytes() for row in range(height))

    def chunk(kind: bytes, data: bytes) -> bytes:
        return (struct.pack(">I", len(data)) + kind + data
                + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF))

    header = struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0)
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", header) + chunk(b"IDAT", zlib.compress(raw, 9))
            + chunk(b"IEND", b""))


def slice_of(result: Workspace, plane: str) -> tuple[np.ndarray, np.ndarray]:
    """The slice of ``plane`` through the base: (largest manipulability, counts), each
    ``(cells across, cells up)``."""
    across, up, cut = PLANES[plane]
    index = int(np.floor(-result.origin[cut] / result.voxel))
    index = min(max(index, 0), result.counts.shape[cut] - 1)
    values = np.take(result.manipulability_max, index, axis=cut)
    counts = np.take(result.counts, index, axis=cut)
    if across > up:  # np.take keeps the remaining axes in order: put 'across' first
        values, counts = values.T, counts.T
    return values, counts


def _slice_image(values: np.ndarray, counts: np.ndarray) -> np.ndarray:
    image = np.full((*values.shape, 3), BACKGROUND, dtype=np.uint8)
    image[counts > 0] = colours(values)[counts > 0]
    image = image.transpose(1, 0, 2)[::-1]  # rows: 'up' from the top down
    return np.repeat(np.repeat(image, SCALE, axis=0), SCALE, axis=1)


def _slice_svg(result: Workspace, plane: str, values: np.ndarray, counts: np.ndarray) -> str:
    width, height = values.shape
    rgb = colours(values)
    rects = [f'<rect x="{i}" y="{height - 1 - j}" width="1" height="1" '
             f'fill="#{rgb[i, j, 0]:02x}{rgb[i, j, 1]:02x}{rgb[i, j, 2]:02x}"/>'
             for i, j in np.argwhere(counts > 0)]
    names = plane.upper()
    return (f'<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 {width} {height}" '
            f'width="{width * SCALE}" height="{height * SCALE}" shape-rendering="crispEdges">'
            f"<title>{names} slice through the base of the {result.frame} frame's workspace, "
            f"voxel {result.voxel:g} m: largest manipulability, blue (low) to red (high)"
            f"</title>{''.join(rects)}</svg>")


def _isometric(result: Workspace) -> tuple[np.ndarray, np.ndarray, np.ndarray, float]:
    """Screen coordinates in [0, 1] of the reached voxels' centres (isometric view), their
    colours, a back-to-front order, and the picture's span in metres."""
    centres = result.centers
    cells = tuple(np.argwhere(result.counts > 0).T)
    x, y, z = centres.T
    u = (x - y) * np.cos(np.pi / 6)
    v = z + (x + y) * 0.5
    depth = x + y - z
    span = max(float(np.ptp(u)), float(np.ptp(v)), 1e-9)
    screen = np.stack([(u - u.min()) / span, 1 - (v - v.min()) / span], axis=-1)
    return screen, colours(result.manipulability_max[cells]), np.argsort(-depth), span


def write_pictures(result: Workspace, folder: str | Path, stem: str = "workspace") -> list[Path]:
    """The three slices and the isometric scatter, SVG and PNG, into ``folder``; the paths."""
    out = Path(folder)
    out.mkdir(parents=True, exist_ok=True)
    written = []
    for plane in PLANES:
        values, counts = slice_of(result, plane)
        svg, image = out / f"{stem}-{plane}.svg", out / f"{stem}-{plane}.png"
        svg.write_text(_slice_svg(result, plane, values, counts))
        image.write_bytes(png(_slice_image(values, counts)))
        written += [svg, image]
    screen, rgb, order, span = _isometric(result)
    size = SCATTER_SIZE
    dot = max(2, int(np.ceil(1.2 * size * result.voxel / span)))  # a voxel's width, no gaps
    picture = np.full((size + dot, size + dot, 3), BACKGROUND, dtype=np.uint8)
    pixels = (screen * (size - 1)).round().astype(int)
    circles = []
    for k in order:
        px, py = pixels[k]
        picture[py:py + dot, px:px + dot] = rgb[k]
        circles.append(f'<circle cx="{px}" cy="{py}" r="{dot / 2:g}" '
                       f'fill="#{rgb[k, 0]:02x}{rgb[k, 1]:02x}{rgb[k, 2]:02x}"/>')
    svg = out / f"{stem}-isometric.svg"
    svg.write_text(f'<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 {size + dot} '
                   f'{size + dot}" width="{size + dot}" height="{size + dot}"><title>The '
                   f"{result.frame} frame's workspace, isometric: the voxels reached, coloured "
                   f"by largest manipulability</title>{''.join(circles)}</svg>")
    image = out / f"{stem}-isometric.png"
    image.write_bytes(png(picture))
    return [*written, svg, image]
