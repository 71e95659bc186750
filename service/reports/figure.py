"""The arm drawn in configuration q: one projection of the frames' 3D points, for TikZ and SVG.

Both the LaTeX (TikZ) and the Markdown (SVG) figure are written from the same
:class:`Figure`, so they show the same picture.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass

import numpy as np

AXIS_COLOURS = ("red", "green", "blue")  # x, y, z
AXIS_NAMES = ("x", "y", "z")
AZIMUTH, ELEVATION = np.radians(-55.0), np.radians(25.0)
WIDTH = 12.0  # figure units: centimetres in TikZ


@dataclass(frozen=True)
class Arrow:
    x0: float
    y0: float
    x1: float
    y1: float
    colour: str
    label: str


@dataclass(frozen=True)
class Figure:
    """2-D geometry in figure units (y up), inside ``[0, width] x [0, height]``."""

    width: float
    height: float
    links: list[tuple[float, float, float, float]]
    arrows: list[Arrow]
    origins: list[tuple[float, float, str]]

    def svg_y(self, y: float) -> float:
        """SVG's y grows downwards."""
        return round(self.height - y, 3)


def projection() -> np.ndarray:
    """The (2, 3) orthographic view: the camera turned by AZIMUTH about z, tilted by ELEVATION."""
    ca, sa, ce, se = np.cos(AZIMUTH), np.sin(AZIMUTH), np.cos(ELEVATION), np.sin(ELEVATION)
    right = np.array([-sa, ca, 0.0])
    up = np.array([-se * ca, -se * sa, ce])
    return np.vstack([right, up])


def build_figure(poses: np.ndarray, names: list[str]) -> Figure:
    """Figure of frames with base poses ``poses`` (n + 1, 4, 4) and their ``names``."""
    P = projection()
    origins3 = poses[:, :3, 3]
    extent = float(np.ptp(origins3, axis=0).max()) if len(origins3) > 1 else 0.0
    axis_length = max(0.15 * extent, 0.05)
    ends3 = origins3[:, None, :] + axis_length * np.swapaxes(poses[:, :3, :3], 1, 2)  # (n+1, 3, 3)
    origins2 = origins3 @ P.T
    ends2 = ends3 @ P.T
    everything = np.vstack([origins2, ends2.reshape(-1, 2)])
    low, high = everything.min(axis=0), everything.max(axis=0)
    span = max(float((high - low).max()), 1e-9)
    margin = 0.08 * WIDTH
    scale = (WIDTH - 2 * margin) / span
    height = float((high - low)[1]) * scale + 2 * margin

    def place(point: np.ndarray) -> tuple[float, float]:
        x, y = (point - low) * scale + margin
        return round(float(x), 3), round(float(y), 3)

    links = [(*place(a), *place(b)) for a, b in itertools.pairwise(origins2)]
    arrows = []
    origins = []
    for k, name in enumerate(names):
        ox, oy = place(origins2[k])
        origins.append((ox, oy, name))
        for axis in range(3):
            ex, ey = place(ends2[k, axis])
            arrows.append(Arrow(ox, oy, ex, ey, AXIS_COLOURS[axis], f"{AXIS_NAMES[axis]}{name}"))
    return Figure(width=WIDTH, height=round(height, 3), links=links, arrows=arrows,
                  origins=origins)
