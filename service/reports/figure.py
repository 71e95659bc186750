"""The arm's frames drawn in four views (front, side, top, isometric), for TikZ and SVG.

One :class:`Panel` per view holds 2-D geometry in centimetres (y up): the links, each frame's
axes, the frame labels placed so that no two overlap (frames whose origins meet in the view
share one label, "1, 2"), a world triad and a scale bar. The LaTeX and the Markdown figure
are both written from these panels, so they cannot disagree; the words (captions, legend)
are in the templates.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

import numpy as np

AXIS_COLOURS = ("axisx", "axisy", "axisz")  # x, y, z: the names both templates define
COLOURS = {"axisx": "D62728", "axisy": "1A7F37", "axisz": "1F5FBF", "link": "9A9A9A",
           "leader": "777777", "black": "000000"}  # hex RGB
PANEL_WIDTH = 8.0  # cm: two panels side by side on A4 or letter
MAX_HEIGHT = 8.0  # cm
MARGIN = 0.6  # cm around the drawing (labels may use it)
FONT_PT = 7.0  # frame labels
_CM_PER_PT = 2.54 / 72.27
_CHAR_WIDTH = 0.65  # of the font size: an upper bound for digits, letters and ", "
_TRIAD_CM = 0.6
_TRIAD_PAD = 0.12  # cm between the triad and the panel's border
_SAME_POINT_CM = 0.05

# name: (camera right, camera up) in world coordinates; the camera looks along
# -(right x up).
VIEWS: dict[str, tuple[np.ndarray, np.ndarray]] = {
    "front": (np.array([1.0, 0.0, 0.0]), np.array([0.0, 0.0, 1.0])),  # looking along +y
    "side": (np.array([0.0, 1.0, 0.0]), np.array([0.0, 0.0, 1.0])),  # looking along -x
    "top": (np.array([1.0, 0.0, 0.0]), np.array([0.0, 1.0, 0.0])),  # looking along -z
}
# The isometric camera sits on one of the four diagonals from above, the one from which the
# frame origins spread most (:func:`isometric_diagonal`); the first of equals.
DIAGONALS = ((1, 1, 1), (-1, 1, 1), (-1, -1, 1), (1, -1, 1))


def isometric_camera(diagonal: tuple[int, int, int]) -> tuple[np.ndarray, np.ndarray]:
    """(camera right, camera up) of the camera on ``diagonal``, looking at the origin, z up."""
    towards_camera = np.array(diagonal, dtype=np.float64) / math.sqrt(3)
    up = np.array([0.0, 0.0, 1.0]) - towards_camera[2] * towards_camera
    up /= np.linalg.norm(up)
    return np.cross(up, towards_camera), up


def isometric_diagonal(origins: np.ndarray) -> tuple[int, int, int]:
    """The diagonal of :data:`DIAGONALS` in whose view the points ``origins`` (n, 3) spread
    most: the largest sum of squared distances from their centroid, projected (m^2)."""
    centred = origins - origins.mean(axis=0)

    def spread(diagonal: tuple[int, int, int]) -> float:
        return round(float(np.square(centred @ np.vstack(isometric_camera(diagonal)).T).sum()),
                     9)
    return max(DIAGONALS, key=spread)


@dataclass(frozen=True)
class Segment:
    x0: float
    y0: float
    x1: float
    y1: float
    colour: str = "link"
    frame: int | None = None  # the frame whose axis this is
    axis: int | None = None  # 0, 1, 2: x, y, z


@dataclass(frozen=True)
class TriadAxis:
    """One base axis of the triad: its arrow and its name, centred at (label_x, label_y)."""

    arrow: Segment
    name: str
    label_x: float
    label_y: float


@dataclass(frozen=True)
class Label:
    """A label centred at (x, y), its box ``width`` x ``height``; ``leader`` joins it to the
    origin it names when it had to be placed away from it."""

    text: str
    x: float
    y: float
    width: float
    height: float
    anchor: tuple[float, float]
    leader: bool
    frames: tuple[int, ...]

    def box(self) -> tuple[float, float, float, float]:
        return (self.x - self.width / 2, self.y - self.height / 2,
                self.x + self.width / 2, self.y + self.height / 2)


@dataclass(frozen=True)
class Panel:
    """One view, in cm, inside ``[0, width] x [0, height]`` (y up); an isometric view names
    its ``diagonal`` (the camera's side of each base axis)."""

    view: str
    width: float
    height: float
    links: list[Segment]
    axes: list[Segment]
    origins: list[tuple[float, float]]
    labels: list[Label]
    triad: list[TriadAxis]  # world axes that the view does not look along
    scale_bar: Segment
    scale_text: str
    diagonal: tuple[int, int, int] | None = None
    font_pt: float = FONT_PT

    @property
    def diagonal_text(self) -> str:
        """The isometric camera's diagonal, e.g. '(1, −1, 1)' with real minus signs."""
        assert self.diagonal is not None
        return "(" + ", ".join(str(v).replace("-", "\u2212") for v in self.diagonal) + ")"

    def svg_y(self, y: float) -> float:
        """SVG's y grows downwards."""
        return round(self.height - y, 3)

    @property
    def font_cm(self) -> float:
        return round(self.font_pt * _CM_PER_PT, 4)


def text_size(text: str, font_pt: float = FONT_PT) -> tuple[float, float]:
    """(width, height) in cm of ``text`` set at ``font_pt``: an upper bound, with padding."""
    em = font_pt * _CM_PER_PT
    return len(text) * _CHAR_WIDTH * em + 0.1, 1.15 * em + 0.06


def _overlaps(a: tuple[float, ...], b: tuple[float, ...]) -> bool:
    return a[0] < b[2] and b[0] < a[2] and a[1] < b[3] and b[1] < a[3]


def _nice_length(span: float) -> float:
    """1, 2 or 5 times a power of ten, about a quarter of ``span``."""
    target = max(span / 4, 1e-12)
    power = 10 ** math.floor(math.log10(target))
    step: float = max((m * power for m in (1, 2, 5) if m * power <= target), default=power)
    return step


def _metres(value: float) -> str:
    return f"{value:g} m" if 1e-3 <= value < 1e4 else f"{value:.0e} m"


def _groups(points: np.ndarray) -> list[list[int]]:
    """Indices of points that meet (within _SAME_POINT_CM), in order of first index."""
    groups: list[list[int]] = []
    for k, p in enumerate(points):
        for group in groups:
            if np.hypot(*(points[group[0]] - p)) < _SAME_POINT_CM:
                group.append(k)
                break
        else:
            groups.append([k])
    return groups


def _crosses(box: tuple[float, float, float, float], s: Segment) -> bool:
    """Whether segment ``s`` passes through ``box`` (Liang-Barsky clipping)."""
    dx, dy = s.x1 - s.x0, s.y1 - s.y0
    low, high = 0.0, 1.0
    for p, q in ((-dx, s.x0 - box[0]), (dx, box[2] - s.x0),
                 (-dy, s.y0 - box[1]), (dy, box[3] - s.y0)):
        if p == 0:
            if q < 0:
                return False
        elif p < 0:
            low = max(low, q / p)
        else:
            high = min(high, q / p)
    return low <= high


_LINE_CLEARANCE = 0.04  # cm between a label's box and an arrow or link (arrowheads included)
_NEAR_RINGS = 3  # rings in which a label looks for room clear of every line


def _place_labels(points: np.ndarray, names: list[str], width: float, height: float,
                  avoid: list[tuple[float, float, float, float]],
                  lines: list[Segment]) -> list[Label]:
    """Greedy placement: for each group of meeting origins, the first candidate position
    around it (nearest first) whose box stays in the panel and clears the labels placed, the
    boxes in ``avoid`` and (within :data:`_NEAR_RINGS` rings) the ``lines``, else the first
    that clears all but the lines; beyond the nearest ring, a leader line joins label and
    origin."""
    placed: list[Label] = []
    directions = [(1, 1), (-1, 1), (1, -1), (-1, -1), (1, 0), (-1, 0), (0, 1), (0, -1)]
    for group in _groups(points):
        text = ", ".join(names[k] for k in group)
        w, h = text_size(text)
        ox, oy = points[group[0]]
        chosen = fallback = None
        for ring in itertools.count():
            radius = 0.12 + 0.35 * ring
            for dx, dy in directions:
                x = ox + dx * (radius + w / 2)
                y = oy + dy * (radius + h / 2)
                box = (x - w / 2, y - h / 2, x + w / 2, y + h / 2)
                inside = box[0] >= 0 and box[1] >= 0 and box[2] <= width and box[3] <= height
                if not inside or any(_overlaps(box, other.box()) for other in placed) \
                        or any(_overlaps(box, a) for a in avoid):
                    continue
                padded = (box[0] - _LINE_CLEARANCE, box[1] - _LINE_CLEARANCE,
                          box[2] + _LINE_CLEARANCE, box[3] + _LINE_CLEARANCE)
                if ring < _NEAR_RINGS and not any(_crosses(padded, s) for s in lines):
                    chosen = (x, y, ring > 0)
                    break
                fallback = fallback or (x, y, ring > 0)
            if chosen is not None or radius > width + height \
                    or (fallback is not None and ring >= _NEAR_RINGS):
                break
        chosen = chosen or fallback
        if chosen is None:  # no room anywhere: stack under the drawing, joined by a leader
            y = -h * (len(placed) + 1)
            chosen = (w / 2, y, True)
        placed.append(Label(text, round(chosen[0], 3), round(chosen[1], 3), round(w, 3),
                            round(h, 3), (round(float(ox), 3), round(float(oy), 3)),
                            chosen[2], tuple(group)))
    return placed


def _triad(P: np.ndarray) -> tuple[list[TriadAxis], float]:
    """The base axes seen through the projection ``P`` (2, 3), drawn from a corner placed so
    that every arrow and name stays inside the panel by :data:`_TRIAD_PAD`; and the height
    of the strip it takes (cm)."""
    w, h = text_size("x")
    half = np.array([w, h]) / 2
    arrows = []
    for axis, name in enumerate("xyz"):
        direction = P[:, axis]
        norm = float(np.hypot(*direction))
        if norm > 1e-9:
            end = _TRIAD_CM * direction
            label = end + direction / norm * (0.08 + half.max())
            arrows.append((axis, name, end, label))
    corners = [np.zeros(2)] + [p for _, _, end, label in arrows
                               for p in (end, label - half, label + half)]
    low, high = np.min(corners, axis=0), np.max(corners, axis=0)
    x0, y0 = _TRIAD_PAD - low[0], _TRIAD_PAD - low[1]
    triad = [TriadAxis(Segment(round(x0, 3), round(y0, 3), round(x0 + float(end[0]), 3),
                               round(y0 + float(end[1]), 3), AXIS_COLOURS[axis]), name,
                       round(x0 + float(label[0]), 3), round(y0 + float(label[1]), 3))
             for axis, name, end, label in arrows]
    return triad, float(y0 + high[1] + _TRIAD_PAD)


def build_panel(poses: np.ndarray, names: list[str], view: str) -> Panel:
    """The frames with base poses ``poses`` (n + 1, 4, 4), labelled ``names``, seen in
    ``view`` (a key of :data:`VIEWS`, or "isometric": from :func:`isometric_diagonal`)."""
    origins3 = poses[:, :3, 3]
    diagonal = isometric_diagonal(origins3) if view == "isometric" else None
    right, up = VIEWS[view] if diagonal is None else isometric_camera(diagonal)
    P = np.vstack([right, up])
    extent = float(np.ptp(origins3, axis=0).max()) if len(origins3) > 1 else 0.0
    extent = max(extent, 0.1)
    # shorter axes as frames crowd: 15 % of the drawing up to 8 frames, then less
    axis_length = 0.15 * extent * min(1.0, math.sqrt(8 / len(names)))
    ends3 = origins3[:, None, :] + axis_length * np.swapaxes(poses[:, :3, :3], 1, 2)
    origins2 = origins3 @ P.T
    ends2 = ends3 @ P.T
    everything = np.vstack([origins2, ends2.reshape(-1, 2)])
    low, high = everything.min(axis=0), everything.max(axis=0)
    span = np.maximum(high - low, 1e-9)
    triad, bottom = _triad(P)  # the strip of the triad and the scale bar
    bottom = max(bottom, 1.2)
    scale = min((PANEL_WIDTH - 2 * MARGIN) / span[0],
                (MAX_HEIGHT - 2 * MARGIN - bottom) / span[1])
    height = float(span[1] * scale + 2 * MARGIN + bottom)
    offset = np.array([(PANEL_WIDTH - span[0] * scale) / 2, MARGIN + bottom]) - low * scale

    def place(point: np.ndarray) -> tuple[float, float]:
        x, y = point * scale + offset
        return round(float(x), 3), round(float(y), 3)

    links = [Segment(*place(a), *place(b)) for a, b in itertools.pairwise(origins2)]
    axes = [Segment(*place(origins2[k]), *place(ends2[k, axis]), AXIS_COLOURS[axis], k, axis)
            for k in range(len(names)) for axis in range(3)
            if np.hypot(*(ends2[k, axis] - origins2[k])) * scale > 1e-3]
    points = np.array([place(p) for p in origins2])
    bar_length = _nice_length(float(span.max()))
    bar = Segment(round(PANEL_WIDTH - MARGIN - bar_length * scale, 3), 0.45,
                  round(PANEL_WIDTH - MARGIN, 3), 0.45, "black")
    avoid = [(0.0, 0.0, PANEL_WIDTH, bottom)]  # the triad and scale-bar strip
    labels = _place_labels(points, names, PANEL_WIDTH, height, avoid, links + axes)
    return Panel(view=view, width=PANEL_WIDTH, height=round(height, 3), links=links, axes=axes,
                 origins=[(float(x), float(y)) for x, y in points], labels=labels, triad=triad,
                 scale_bar=bar, scale_text=_metres(bar_length), diagonal=diagonal)


def build_figure(poses: np.ndarray, names: list[str]) -> list[Panel]:
    """The four views of one configuration."""
    return [build_panel(poses, names, view) for view in (*VIEWS, "isometric")]
