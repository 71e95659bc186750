"""The report read as a grader reads it: every page typeset without overfull boxes for any
chain the service accepts, figures whose labels never overlap, comments that say what the
numbers say, Markdown that pandoc and a CommonMark parser read, and any name that prints."""

from __future__ import annotations

import base64
import json
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import httpx
import numpy as np
import pytest
from markdown_it import MarkdownIt

import kinematics as K
from service.reports import lualatex, pdf, typeset
from service.reports.cli import main as report_main
from service.reports.comments import angle
from service.reports.context import ReportInput, build_context, user_text
from service.reports.engines import MissingCharacterError, PdfError
from service.reports.figure import text_size
from service.reports.filters import decimal_aligned, number
from service.reports.prose import plain
from service.reports.render import figure_svgs, render, templates_dir

from ..npm import npm_install
from ..reference import PRINTED_5T3, PRINTED_bTe
from .server import running_server
from .test_reports import needs_pdftotext, needs_tex, pdf_bytes_text, tool_chain, visible

ARM = K.assignment_arm()
VIEW_CAPTIONS = ["Front view, looking along", "Side view, looking along",
                 "Top view, looking down along", "Isometric view, from the"]


def long_names_chain() -> K.Chain:
    """Five links whose frames have names of 64 characters (the service's longest)."""
    links = []
    for j in range(5):
        name = f"{'very_long_urdf_style_link_name_' * 3}"[:62] + f"{j:02d}"
        T = K.transform_from(K.rotation_x(np.pi / 2 if j % 2 else 0.0), [0.1, 0.0, 0.2])
        links.append(K.Link(T, "revolute", name=name))
    return K.Chain(links=tuple(links), name="L" * 200, base_name="b" * 64)


CHAINS = {
    **{name: (K.get_robot(name).chain, K.get_robot(name).q) for name in K.ROBOTS},
    "30 links": (tool_chain(29), np.linspace(-1.0, 1.0, 29)),
    "64-character names": (long_names_chain(), np.full(5, 0.3)),
}


def pages_as_rgb(data: bytes, folder: Path) -> list[np.ndarray]:
    """Every page rendered by pdftoppm (PPM, 40 dpi) as an (h, w, 3) array, in page order."""
    (folder / "r.pdf").write_bytes(data)
    subprocess.run(["pdftoppm", "-r", "40", str(folder / "r.pdf"), str(folder / "p")],
                   check=True, timeout=120)
    pages = []
    for path in sorted(folder.glob("p*.ppm"), key=lambda p: int(p.stem.split("-")[-1])):
        raw = path.read_bytes()
        header = raw.split(b"\n", 3)  # P6, width height, maxval, pixels
        width, height = map(int, header[1].split())
        pages.append(np.frombuffer(header[3], dtype=np.uint8)[:width * height * 3]
                     .reshape(height, width, 3))
    return pages


def page_text(data: bytes, page: int) -> str:
    result = subprocess.run(["pdftotext", "-f", str(page), "-l", str(page), "-", "-"],
                            input=data, capture_output=True, check=True, timeout=60)
    return result.stdout.decode()


def pdf_text(data: bytes) -> str:
    result = subprocess.run(["pdftotext", "-", "-"], input=data, capture_output=True,
                            check=True, timeout=60)
    return result.stdout.decode().replace("\u2212", "-")


def check_pages(data: bytes, folder: Path, *, margin_px: int | None = None) -> None:
    """At least 5 pages, none blank, red x-axes on the figures' pages; with ``margin_px``,
    nothing drawn in the right margin (Typst reports no overfull boxes: the pixels do)."""
    pages = pages_as_rgb(data, folder)
    assert len(pages) >= 5
    assert all(page.std() > 1.0 for page in pages)  # no blank page
    for index, page in enumerate(pages, start=1):  # the figures' pages show red x-axes
        if re.search(r"Figure [12]: The frames", page_text(data, index)):
            red = (page[..., 0] > 150) & (page[..., 1] < 110) & (page[..., 2] < 110)
            assert red.sum() > 20, index
        if margin_px is not None:
            assert (page[:, -margin_px:] > 245).all(), f"page {index}: ink in the margin"


@needs_tex
@pytest.mark.parametrize("name", list(CHAINS))
def test_every_page_typesets_within_the_margins(name, tmp_path):
    chain, q = CHAINS[name]
    request = ReportInput(chain=chain, q=q)
    context = build_context(request)
    compiled = lualatex.compile_tex(render("latex", context), fields=user_text(request))
    assert all(width <= 1.0 for width in compiled.overfull_boxes()), compiled.overfull_boxes()
    check_pages(compiled.pdf, tmp_path)
    text = " ".join(pdf_text(compiled.pdf).split())
    for caption in VIEW_CAPTIONS:
        assert text.count(caption) == 2, caption  # in both figures
    assert "Figure 1: The frames at the zero configuration" in text
    assert "Figure 2: The frames at the configuration q" in text
    for panel in context["figures"]["q"]:
        for label in panel.labels:
            assert label.text in text


@needs_pdftotext
@pytest.mark.parametrize("name", list(CHAINS))
def test_every_typst_page_stays_within_the_margins(name, tmp_path):
    chain, q = CHAINS[name]
    request = ReportInput(chain=chain, q=q)
    data = pdf.report_pdf(build_context(request), fields=user_text(request), engine="typst")
    check_pages(data, tmp_path, margin_px=25)  # 2 cm is 31 px at 40 dpi
    text = " ".join(pdf_bytes_text(data).split())
    assert "Figure 1: The frames at the zero configuration, in four views" in text
    assert "Figure 2: The frames at the configuration q, in four views" in text


ACCENTED = K.Chain(links=tuple(K.Link(K.transform_from(np.eye(3), [0, 0, 0.2]), "revolute",
                                      name=n) for n in ("épaule", "θ1", "coude")),
                   name="Bras de Zoë Ångström")
NAMES = {  # chain, q, words the PDF shows
    "assignment arm": (ARM.chain, ARM.q, ["-0.7039", "0.5155", "-0.3248"]),
    "30 links": (*CHAINS["30 links"], ["29-joint arm with tool"]),
    "épaule, θ1, Zoë Ångström": (ACCENTED, np.array([0.1, 0.2, 0.3]),
                                 ["épaule", "θ1", "Bras de Zoë Ångström"]),
}


@needs_tex
@pytest.mark.parametrize("program", ["pdflatex", "xelatex", "lualatex"])
@pytest.mark.parametrize("name", list(NAMES))
def test_the_tex_compiles_unchanged_with_every_engine(program, name):
    """Overleaf compiles with pdfLaTeX unless told otherwise: the same .tex, three engines,
    no error and no overfull box above 1 pt, and the names print."""
    chain, q, words = NAMES[name]
    request = ReportInput(chain=chain, q=q, author="Zoë Ångström")
    tex = render("latex", build_context(request))
    assert "!TeX program" not in tex  # pdfLaTeX prints every character here
    compiled = lualatex.compile_tex(tex, fields=user_text(request), program=program)
    assert all(width <= 1.0 for width in compiled.overfull_boxes()), compiled.overfull_boxes()
    text = pdf_bytes_text(compiled.pdf)
    for word in [*words, "Zoë Ångström"]:
        assert word in text, word


@needs_tex
@pytest.mark.parametrize("program", ["pdflatex", "lualatex"])
def test_a_title_and_names_that_start_with_a_bracket_compile(program):
    """After the title's line break ``\\`` a ``[`` was read as its optional length
    (pdfLaTeX: "Missing number"; the service's 422 pdf_failed): brackets are text."""
    chain = K.Chain(links=tuple(K.Link(K.transform_from(np.eye(3), [0, 0, 0.2]), "revolute",
                                       name=n) for n in ("[1]", "]2[")), name="[draft] arm")
    request = ReportInput(chain=chain, q=np.array([0.1, 0.2]), author="[me]")  # the title:
    # the chain's name
    compiled = lualatex.compile_tex(render("latex", build_context(request)),
                                    fields=user_text(request), program=program)
    text = " ".join(pdf_bytes_text(compiled.pdf).split())
    for words in ("kinematics: [draft] arm", "[me]", "[1]", "]2["):
        assert words in text, words


def test_a_character_pdflatex_cannot_print_names_lualatex_at_the_top():
    chain = K.Chain.from_transforms([np.eye(4)], [0], name="рука")
    tex = render("latex", build_context(ReportInput(chain=chain, q=[0.0])))
    first, second = tex.splitlines()[:2]
    assert first == "% !TeX program = lualatex"
    assert "U+0440 CYRILLIC SMALL LETTER ER" in second


def boxes_overlap(a, b) -> bool:
    return a[0] < b[2] and b[0] < a[2] and a[1] < b[3] and b[1] < a[3]


@pytest.mark.parametrize("name", list(CHAINS))
def test_figure_labels_never_overlap_and_name_every_frame(name):
    chain, q = CHAINS[name]
    context = build_context(ReportInput(chain=chain, q=q))
    for figure in ("zero", "q"):
        for panel in context["figures"][figure]:
            labelled = sorted(k for label in panel.labels for k in label.frames)
            assert labelled == list(range(chain.n_links + 1)), panel.view
            for label in panel.labels:
                w, h = text_size(label.text)  # the box from the text, not the code's own box
                box = (label.x - w / 2, label.y - h / 2, label.x + w / 2, label.y + h / 2)
                assert box[0] >= 0 and box[2] <= panel.width and box[1] >= 0
                assert box[3] <= panel.height
                for other in panel.labels:
                    if other is not label:
                        assert not boxes_overlap(box, other.box()), (label.text, other.text)
                if not label.leader:  # beside its origin
                    assert abs(label.x - label.anchor[0]) < w / 2 + 0.5
                    assert abs(label.y - label.anchor[1]) < h / 2 + 0.5


def test_frames_that_meet_share_one_label():
    """At q = 0 every origin of the assignment arm lies on the base's z-axis: seen from the
    top they all meet in one point, so one label names all eight frames."""
    context = build_context(ReportInput(chain=ARM.chain, q=np.zeros(7)))
    top = next(p for p in context["figures"]["zero"] if p.view == "top")
    assert [label.text for label in top.labels] == ["b, 1, 2, 3, 4, 5, 6, e"]
    front = next(p for p in context["figures"]["zero"] if p.view == "front")
    assert len(front.labels) == 8  # every origin at its own height


def test_scale_bar_is_to_scale():
    context = build_context(ReportInput(chain=ARM.chain, q=ARM.q))
    for panel in context["figures"]["q"]:
        # b -> 1 is 0.105 m along z: the same length in cm per metre as the bar
        b, one = np.array(panel.origins[0]), np.array(panel.origins[1])
        metres = float(panel.scale_text.split()[0])
        bar = panel.scale_bar.x1 - panel.scale_bar.x0
        if panel.view != "top":
            drawn = np.hypot(*(one - b))
            expected = 0.105 * bar / metres * (np.sqrt(2 / 3) if panel.view == "isometric"
                                               else 1.0)
            assert drawn == pytest.approx(expected, abs=2e-3), panel.view


def projected_spread(points: np.ndarray, diagonal) -> float:
    """Sum of squared distances from the centroid of ``points`` seen along ``diagonal``:
    each distance less its part along the line of sight (no camera basis needed)."""
    d = np.array(diagonal, dtype=float) / np.linalg.norm(diagonal)
    centred = points - points.mean(axis=0)
    return float((centred ** 2).sum() - ((centred @ d) ** 2).sum())


def test_the_isometric_view_is_the_diagonal_from_which_the_arm_spreads():
    """At the assignment's q the arm's horizontal part runs along (-1, -1, 0): from (1, 1, 1)
    it collapses onto one vertical line. The view taken is the diagonal from above with the
    largest spread, and the panel draws the origins as seen from it (distances to scale)."""
    diagonals = [(1, 1, 1), (-1, 1, 1), (-1, -1, 1), (1, -1, 1)]
    origins = K.forward_kinematics(ARM.chain, ARM.q).base_transforms[:, :3, 3]
    spreads = {d: projected_spread(origins, d) for d in diagonals}
    context = build_context(ReportInput(chain=ARM.chain, q=ARM.q))
    iso = next(p for p in context["figures"]["q"] if p.view == "isometric")
    assert spreads[iso.diagonal] == pytest.approx(max(spreads.values()))
    assert spreads[iso.diagonal] > 1.2 * spreads[(1, 1, 1)]
    drawn = np.array(iso.origins)
    assert np.ptp(drawn[:, 0]) > 0.5 * iso.width  # not one vertical line
    d = np.array(iso.diagonal) / np.sqrt(3)
    for i, j in [(0, 7), (2, 5), (3, 6)]:
        delta = origins[j] - origins[i]
        seen = np.sqrt(delta @ delta - (delta @ d) ** 2)  # metres, across the line of sight
        metres = float(iso.scale_text.split()[0])
        cm_per_m = (iso.scale_bar.x1 - iso.scale_bar.x0) / metres
        assert np.hypot(*(drawn[j] - drawn[i])) == pytest.approx(seen * cm_per_m, abs=2e-3)
    svg = figure_svgs(context)["q"]
    assert f"(d) Isometric: from the {iso.diagonal_text} diagonal" in svg


def segment_meets_box(segment, box, samples: int = 400) -> bool:
    """Whether any of ``samples`` points along the segment lies inside ``box``."""
    t = np.linspace(0.0, 1.0, samples)
    x = segment.x0 + t * (segment.x1 - segment.x0)
    y = segment.y0 + t * (segment.y1 - segment.y0)
    return bool(((x > box[0]) & (x < box[2]) & (y > box[1]) & (y < box[3])).any())


@pytest.mark.parametrize("q", [ARM.q, np.zeros(7)], ids=["q", "zero"])
def test_labels_clear_every_arrow_and_the_triad_stays_inside(q):
    context = build_context(ReportInput(chain=ARM.chain, q=q))
    for panel in context["figures"]["q"]:
        for label in panel.labels:
            w, h = text_size(label.text)
            box = (label.x - w / 2, label.y - h / 2, label.x + w / 2, label.y + h / 2)
            for segment in panel.axes:
                assert not segment_meets_box(segment, box), (panel.view, label.text)
        assert len(panel.triad) == (2 if panel.view != "isometric" else 3)
        for axis in panel.triad:
            w, h = text_size(axis.name)
            assert w / 2 < axis.label_x < panel.width - w / 2, (panel.view, axis.name)
            assert h / 2 < axis.label_y < panel.height - h / 2, (panel.view, axis.name)
            for x, y in ((axis.arrow.x0, axis.arrow.y0), (axis.arrow.x1, axis.arrow.y1)):
                assert 0 < x < panel.width and 0 < y < panel.height


@needs_pdftotext
def test_typst_figures_follow_their_text_with_typeset_titles_and_whole_captions():
    """Each figure stands where the text puts it (after the joint table; after Q1.3's
    method), never inside a list; the panel titles have real minus signs; the caption keeps
    its ';' after the colour legend."""
    data = pdf.report_pdf(build_context(ReportInput(chain=ARM.chain, q=ARM.q)))
    text = subprocess.run(["pdftotext", "-", "-"], input=data, capture_output=True,
                          check=True).stdout.decode()
    assert text.index("Course codes") < text.index("Figure 1:") \
        < text.index("Frame 1 relative to frame b")
    assert text.index("getTransformWrtBase") < text.index("Figure 2:") \
        < text.index("The end-effector\n")  # after Q1.3's method, before its first list
    assert "(b) Side: looking along \u2212x" in text and "looking along -" not in text
    assert " ".join(pdf_bytes_text(data).split()).count("z blue; grey lines") == 2


@pytest.fixture(scope="module")
def context():
    return build_context(ReportInput(chain=ARM.chain, q=ARM.q))


def word_boxes(data: bytes) -> list[tuple[str, float, float, float]]:
    """(word, xMin, xMax, yMin) of every word of the PDF's pages, from ``pdftotext -bbox``
    (points; pages one below the other)."""
    result = subprocess.run(["pdftotext", "-bbox", "-", "-"], input=data, capture_output=True,
                            check=True, timeout=60)
    words, page_top = [], 0.0
    for line in result.stdout.decode().splitlines():
        if "<page " in line:
            page_top += 1000.0
        found = re.search(r'xMin="([\d.]+)" yMin="([\d.]+)" xMax="([\d.]+)" yMax="[\d.]+">(.*)<',
                          line)
        if found:
            x0, y0, x1, word = found.groups()
            words.append((word.replace("\u2212", "-"), float(x0), float(x1),
                          page_top + float(y0)))
    return words


@needs_pdftotext
def test_typst_matrices_line_up_their_decimal_points_with_room_between_columns():
    """The printed 5T3 and bTe: each column's entries end at one x (right-aligned, same
    decimals: the decimal points line up), 0.8 em at least between columns and from the
    bracket, i.e. no entry touches its neighbour."""
    data = pdf.report_pdf(build_context(ReportInput(chain=ARM.chain, q=ARM.q)))
    lines: dict[float, list[tuple[str, float, float, float]]] = {}
    for word in word_boxes(data):  # a matrix row's entries share one baseline
        lines.setdefault(round(word[3], 1), []).append(word)
    ordered = [sorted(lines[y], key=lambda w: w[1]) for y in sorted(lines)]

    def run_of(line, row):
        texts = [w[0] for w in line]
        starts = [k for k in range(len(texts) - 3) if texts[k:k + 4] == row]
        return line[starts[0]:starts[0] + 4] if starts else None
    for printed_matrix in (PRINTED_5T3, PRINTED_bTe):
        rows = [[number(v) for v in row] for row in printed_matrix]
        found, k = [], 0
        for row in rows:  # each row on the first line after the row above that holds it
            k = next(i for i in range(k, len(ordered)) if run_of(ordered[i], row))
            found.append(run_of(ordered[k], row))
            k += 1
        assert all(run[0][3] - found[0][0][3] < 60 for run in found)  # one matrix
        for column in range(4):
            ends = [run[column][2] for run in found]
            assert max(ends) - min(ends) < 0.1, (printed_matrix, column, ends)
            if column:
                gaps = [run[column][1] - run[column - 1][2] for run in found]
                assert min(gaps) > 0.8 * 11, (printed_matrix, column, gaps)


def test_exact_matrices_pad_each_entry_to_its_columns_decimals():
    assert decimal_aligned([[1, 0.105], [0, 0.1055], [-1, 2.5]], "exact") == [
        [("1", ""), ("0.105", "0")], [("0", ""), ("0.1055", "")], [("-1", ""), ("2.500", "0")]]
    assert decimal_aligned([[1.0, 0.0], [0.0, 0.11]], "exact") == [
        [("1", ""), ("0", ".000")], [("0", ""), ("0.110", "")]]


def test_positions_have_one_precision_and_still_joints_say_so(context):
    every = [*context["bTe_sentences"], *context["pair"]["sentences"],
             *(s for link in context["links"] for s in link["sentences"]),
             *(link["motion"] for link in context["links"])]
    for sentence in every:
        for vector in re.findall(r"\(([^()]*)\) m\b", plain(sentence)):
            decimals = {len(c.strip().partition(".")[2]) for c in vector.split(",")}
            assert len(decimals) == 1, sentence
    assert "(0.2298, 0.0000, \u22120.3248) m in frame 5" in plain(context["pair"]["sentences"][0])
    J = K.jacobian(ARM.chain, ARM.q)
    for k, sentence in enumerate(context["jacobian"]["column_sentences"]):
        still = np.linalg.norm(J[3:, k]) < 5e-5  # prints as 0.0000 m/s
        assert ("its origin does not move" in sentence) == still, sentence
        assert "0.0000 m/s" not in plain(sentence)
    assert sum("does not move" in s for s in context["jacobian"]["column_sentences"]) == 2


def test_lost_directions_are_said_as_one_phrase(context):
    rank_drop = next(s for s in context["jacobian"]["zero_sentences"] if "rank-deficient" in s)
    text = plain(rank_drop)
    assert "any combination of (" in text and "); (" not in text


@needs_pdftotext
def test_long_names_break_without_characters_a_copy_would_carry():
    """Names of 64 characters wrap in the PDF's table cells and headings, and a copy of the
    text (pdftotext) carries the names as typed, with no U+200B; the figures' labels are
    text too, found by pdftotext in both figures."""
    chain, q = CHAINS["64-character names"]
    request = ReportInput(chain=chain, q=q)
    context = build_context(request)
    data = pdf.report_pdf(context, fields=user_text(request))
    raw = subprocess.run(["pdftotext", "-", "-"], input=data, capture_output=True,
                         check=True).stdout.decode()
    assert "\u200b" not in raw
    lines = raw.splitlines()
    name = chain.frame_names[1]
    assert any(line and line != name and name.startswith(line) for line in lines)  # wraps
    assert "".join(raw.split()).count(name) >= 3  # table, joint table, headings
    figure_pages = [page for page in raw.split("\f")  # pdftotext ends each page with a \f
                    if "Figure 1: The frames" in page or "Figure 2: The frames" in page]
    assert len(figure_pages) == 2
    for page in figure_pages:
        words = page.split()
        for title in ("Front:", "Side:", "Top:", "Isometric:"):
            assert title in words
        for panel in context["figures"]["zero"]:
            assert all(word in words for label in panel.labels
                       for word in label.text.split(", ")), panel.view


# ---- comments from the numbers ------------------------------------------------------------

def joined(text: str) -> str:
    """The Markdown report's words, its inline math's delimiters dropped: ``$`q`$`` -> ``q``."""
    return visible("markdown", text)


def test_coincident_and_parallel_axes_sentences_follow_the_configuration():
    """At q = 0 joints 1, 3, 5 and 7 turn about the base's z-axis (hand: every origin is on
    it and their z-axes are vertical), so their columns are identical; at the assignment's q
    only joints 5 and 7 still share a line (joint 6 slides along it), and 2 and 4 are
    parallel (both along (-0.7071, 0.7071, 0) by the printed matrices)."""
    zero = joined(render("markdown", build_context(ReportInput(chain=ARM.chain, q=ARM.q))))
    assert ("Joints 1, 3, 5 and 7 have identical columns at the zero configuration" in zero)
    assert "Joints 5 and 7 have identical columns at q" in zero
    assert "Joints 1, 3, 5 and 7 have identical columns at q" not in zero
    assert "The axes of joints 2 and 4 are parallel at q." in zero
    rng = np.random.default_rng(3)
    other = joined(render("markdown", build_context(ReportInput(
        chain=ARM.chain, q=rng.uniform(-2, 2, 7)))))
    assert "The axes of joints 2 and 4 are parallel at q." not in other
    assert "Joints 5 and 7 have identical columns at q" in other  # structural, at every q


def test_rank_sentences_match_an_svd_computed_here():
    J0 = K.jacobian(ARM.chain, np.zeros(7))
    sigma = np.linalg.svd(J0, compute_uv=False)
    assert int((sigma > 1e-9).sum()) == 4
    text = joined(render("markdown", build_context(ReportInput(chain=ARM.chain, q=ARM.q))))
    assert "J is rank-deficient at the zero configuration (rank 4, less than 6)" in text
    assert "its rank is 6" in text and "J has full rank 6 at q" in text
    assert "1-dimensional null space" in text
    sigma_q = np.linalg.svd(K.jacobian(ARM.chain, ARM.q), compute_uv=False)
    assert ", ".join(f"{s:.4f}" for s in sigma_q) in text
    manipulability = np.sqrt(np.linalg.det(K.jacobian(ARM.chain, ARM.q)
                                           @ K.jacobian(ARM.chain, ARM.q).T))
    assert f"is {manipulability:.4f}." in text


def test_end_effector_and_link_motion_sentences_come_from_the_printed_matrices():
    text = joined(render("markdown", build_context(ReportInput(chain=ARM.chain, q=ARM.q))))
    x, y, z = (PRINTED_bTe[i][3] for i in range(3))
    match = re.search(r"The origin of frame 7 is at \((\S+), (\S+), (\S+)\) m in the base "
                      r"frame, (\S+) m from its origin\.", text)
    assert match
    np.testing.assert_allclose([float(v) for v in match.groups()[:3]], [x, y, z], atol=1e-4)
    assert float(match.group(4)) == pytest.approx(np.sqrt(x * x + y * y + z * z), abs=2e-4)
    assert "Its z-axis points along (-0.7071, -0.7071, 0.0000) in the base frame." in text
    assert "minus" not in text
    # frame 1 turns by q1 = pi/4 about z: 45.00 degrees between 1T0 and 1T(q)
    assert r"frame 1 is turned by 0.7854 rad (45.00^\circ) about its own z-axis" in text
    assert r"differs from that of the zero configuration by a rotation of 45.00^\circ" in text
    # frame 6 slides 0.15 m along its z: origin from (0, 0, 0.095) to (0, 0, 0.245) in frame 5
    assert "frame 6 slides 0.150 m along its own z-axis" in text
    assert "moves from (0.000, 0.000, 0.095) to (0.000, 0.000, 0.245) m" in text
    assert "q_{3} = 0 (modulo a full turn)" in text


def test_sample_twist_is_J_times_the_stated_rates():
    text = joined(render("markdown", build_context(ReportInput(chain=ARM.chain, q=ARM.q))))
    twist = K.jacobian(ARM.chain, ARM.q) @ np.full(7, 0.1)
    assert f"J \\dot q = [{', '.join(number(v) for v in twist)}]" in text


def test_frame_to_frame_check_and_base_case():
    text = joined(render("latex", build_context(ReportInput(chain=ARM.chain, q=ARM.q))))
    assert re.search(r"holds to \$\d\.\d \\times 10\^\{-\d\d\}\$ \(largest difference", text)
    base = joined(render("latex", build_context(ReportInput(chain=ARM.chain, q=ARM.q,
                                                            frame=3, wrt=0))))
    assert "Frame $a$ is the base" in base and r"\right)^{-1}" not in base.split(
        "with respect to frame b")[1].split("Check")[0]


def test_fixed_links_have_no_joint_axis():
    chain = tool_chain(3)
    text = render("markdown", build_context(ReportInput(chain=chain, q=np.zeros(3))))
    assert "| fixed | none: the link is rigidly attached |" in text
    assert "a fixed link has no joint, no code and no entry in q" in joined(text)


# ---- numbers a human reads ------------------------------------------------------------------

def test_huge_values_print_short_and_angles_wrapped():
    assert plain(angle(7.0)) == "7.0000 rad (401.07°, i.e. 0.7168 rad = 41.07°)"
    assert plain(angle(-np.pi)) == "\u22123.1416 rad (\u2212180.00°, i.e. 3.1416 rad = 180.00°)"
    assert plain(angle(0.5)) == "0.5000 rad (28.65°)"
    assert number(1.7e127) == "1.7000e+127" and number(-2.5e6) == "-2.5000e+06"
    chain = K.Chain.from_transforms([K.transform_from(np.eye(3), [0, 0, 1e8])], [1])
    text = render("markdown", build_context(ReportInput(chain=chain, q=[1e9])))
    assert max(len(token) for token in text.split() if "data:image" not in token) < 200
    assert "**pass**" in text  # the finite-difference tolerance scales with the reach


def test_zero_configuration_matrices_print_exact_integers():
    text = render("latex", build_context(ReportInput(chain=ARM.chain, q=ARM.q)))
    # the assignment prints 1T0 as [1 0 0 0; 0 1 0 0; 0 0 1 0.105; 0 0 0 1]
    # (the integers of the last column padded invisibly to its 3 decimals: points aligned)
    assert ("1 & 0 & 0 & 0\\phantom{.000} \\\\\n0 & 1 & 0 & 0\\phantom{.000} \\\\\n"
            "0 & 0 & 1 & 0.105 \\\\\n0 & 0 & 0 & 1\\phantom{.000}") in text


def test_cover_paper_author_group_date():
    context = build_context(ReportInput(chain=ARM.chain, q=ARM.q, author="Ada Lovelace",
                                        group="7", date="14 December 2026", paper="letter"))
    tex = render("latex", context)
    assert "letterpaper" in tex and "Ada Lovelace" in tex and "Group 7" in tex
    assert r"\date{14 December 2026}" in tex
    assert "a4paper" in render("latex", build_context(ReportInput(chain=ARM.chain, q=ARM.q)))
    md = render("markdown", context)
    assert "Ada Lovelace, group 7, 14 December 2026" in md


# ---- Markdown where students put it ---------------------------------------------------------

def test_every_matrix_is_in_a_math_block_for_commonmark():
    text = render("markdown", build_context(ReportInput(chain=ARM.chain, q=ARM.q)))
    tokens = MarkdownIt("commonmark").enable("table").parse(text)
    math_blocks = [t.content for t in tokens if t.type == "fence" and t.info == "math"]
    matrices = [b for b in math_blocks if b.startswith("{}^") and r"\begin{bmatrix}" in b]
    assert len(matrices) == 2 * 7 + 2  # 7 iTj_0, 7 iTj(q), bTe, 5T3
    assert len(math_blocks) == len(matrices) + 3  # the formulas of Q1.2 (two) and Q1.4
    outside = re.sub(r"\$`[^`]*`\$", "", re.sub(r"```math\n.*?```", "", text, flags=re.S))
    assert "\\begin" not in outside and "\\\\" not in outside  # no math left to CommonMark
    inline = [t for t in tokens if t.type == "inline"]
    assert not any("\\\\" in child.content for t in inline for child in t.children or []
                   if child.type == "text")  # no math left to CommonMark's escapes


def test_names_in_math_are_math_safe():
    chain = K.Chain(links=(K.Link(K.transform_from(np.eye(3), [0, 0, 0.1]), "revolute",
                                  name="base_link2"),
                           K.Link(K.transform_from(np.eye(3), [0, 0, 0.1]), "revolute",
                                  name="a"),), base_name="world")
    text = render("markdown", build_context(ReportInput(chain=chain, q=[0.1, 0.2])))
    for block in re.findall(r"```math\n(.*?)```", text, re.S):
        assert "base" not in block and "\\_" not in block and "world" not in block
    assert "| 1 | $`1`$ | base\\_link2 |" in text  # the key: symbol 1 stands for base_link2


@pytest.fixture(scope="module")
def markdown_report(tmp_path_factory) -> Path:
    folder = tmp_path_factory.mktemp("md")
    assert report_main(["--output", str(folder / "report.md")]) == 0
    return folder / "report.md"


@pytest.mark.skipif(shutil.which("pandoc") is None, reason="pandoc missing: "
                    "bash .ci/system-packages installs it")
def test_pandoc_reads_the_math_and_writes_html(markdown_report):
    lua = templates_dir() / "gfm-math.lua"
    html = subprocess.run(["pandoc", "-f", "gfm", "--lua-filter", str(lua), "-t", "html",
                           "--mathjax", str(markdown_report)], capture_output=True, text=True,
                          check=True, timeout=60).stdout
    assert html.count('<span class="math display">') == 2 * 7 + 2 + 3
    assert html.count('<span class="math inline">') >= 10
    assert "```" not in html and "$`" not in html
    assert 'src="report-zero.svg"' in html and 'src="report-q.svg"' in html


needs_rsvg = pytest.mark.skipif(
    shutil.which("rsvg-convert") is None and os.environ.get("CI") != "true",
    reason="rsvg-convert not installed (Debian: librsvg2-bin), pandoc's SVG converter")


@needs_tex
@needs_rsvg
@pytest.mark.skipif(shutil.which("pandoc") is None and os.environ.get("CI") != "true",
                    reason="pandoc missing")
def test_pandoc_writes_a_pdf_as_the_readme_says(markdown_report, tmp_path):
    """The README's recipe as it stands, in the report's folder: pandoc's default engine
    (pdflatex) takes the text (no U+2212 and the like) and, through rsvg-convert, both SVG
    figures beside it."""
    out = tmp_path / "report.pdf"
    filter_path = subprocess.run([sys.executable, "-m", "service.reports", "--pandoc-filter"],
                                 capture_output=True, text=True, check=True).stdout.strip()
    result = subprocess.run(["pandoc", "-f", "gfm", "--lua-filter", filter_path,
                             markdown_report.name, "-o", str(out)], capture_output=True,
                            text=True, timeout=300, check=False, cwd=markdown_report.parent)
    assert result.returncode == 0, result.stderr
    pdf_words = pdf_text(out.read_bytes())
    assert "-0.7039" in pdf_words and "Q1.4" in pdf_words
    red_pages = sum(1 for page in pages_as_rgb(out.read_bytes(), tmp_path)
                    if ((page[..., 0] > 150) & (page[..., 1] < 110) & (page[..., 2] < 110))
                    .sum() > 20)
    assert red_pages >= 2  # both figures drawn (their red x-axes), not dropped


def test_markdown_sets_the_template_words_math_as_math(markdown_report):
    """The README: every format sets symbols and signed numbers as math; the template's own
    words too, not ASCII stand-ins."""
    text = markdown_report.read_text()
    for ascii_math in ("frame i = j - 1", "(3 x 3)", "| q1 |", "looking along -x",
                       "along -z", "| wx |", "at the configuration q,"):
        assert ascii_math not in text, ascii_math
    for math_text in ("frame $`i = j - 1`$", "($`3 \\times 3`$)", "$`q_{1}`$",
                      "looking along $`-x`$", "$`\\omega_x`$", "$`-0.7071`$"):
        assert math_text in text, math_text


def test_stdout_figures_are_data_uris_of_the_svgs():
    context = build_context(ReportInput(chain=ARM.chain, q=ARM.q))
    text = render("markdown", context)
    uris = re.findall(r"\]\(data:image/svg\+xml;base64,([A-Za-z0-9+/=]+)\)", text)
    assert [base64.b64decode(u).decode() for u in uris] == list(figure_svgs(context).values())


# ---- any name prints ------------------------------------------------------------------------

GREEK_NAMES = ["θ1", "épaule", "∑-joint"]


def greek_request() -> ReportInput:
    links = tuple(K.Link(K.transform_from(np.eye(3), [0, 0, 0.2]), "revolute", name=n)
                  for n in GREEK_NAMES)
    chain = K.Chain(links=links, name="Bras à θ variable ∑")
    return ReportInput(chain=chain, q=[0.1, 0.2, 0.3], author="Zoë Ångström")


@pytest.mark.parametrize("engine", [pytest.param("typst", marks=needs_pdftotext),
                                    pytest.param("lualatex", marks=needs_tex)])
def test_greek_accents_and_symbols_print(engine):
    request = greek_request()
    data = pdf.report_pdf(build_context(request), fields=user_text(request), engine=engine)
    text = pdf_text(data)
    for word in [*GREEK_NAMES, "Bras à θ variable ∑", "Zoë Ångström"]:
        assert word in text, word


@pytest.mark.parametrize("engine", ["typst", pytest.param("lualatex", marks=needs_tex)])
def test_a_character_no_font_has_is_a_named_error(engine):
    links = (K.Link(K.transform_from(np.eye(3), [0, 0, 0.2]), "revolute", name="肘"),)
    chain = K.Chain(links=links, name="arm")
    request = ReportInput(chain=chain, q=[0.1])
    with pytest.raises(MissingCharacterError) as caught:
        pdf.report_pdf(build_context(request), fields=user_text(request), engine=engine)
    assert caught.value.character == "肘" and caught.value.field == "the name of frame 1"
    assert "U+8098" in str(caught.value) and "the name of frame 1" in str(caught.value)


def test_typst_knows_which_characters_its_fonts_have():
    """Typst draws a box for a character of no font, silently: the check sets it alone."""
    assert typeset.missing_character(["Zoë Ångström θ1 ∑ Жук"]) is None
    assert typeset.missing_character(["ok", "a 肘 b"]) == "肘"
    assert typeset.missing_character(["\U000F0001"]) == "\U000F0001"  # private use


# ---- the report over HTTP -------------------------------------------------------------------

@pytest.mark.parametrize("engine", [pytest.param("typst", marks=needs_pdftotext),
                                    pytest.param("lualatex", marks=needs_tex)])
def test_api_report_as_pdf(client, engine):
    r = client.post("/v1/report", json={"robot": "assignment2", "format": "pdf",
                                        "pdf_engine": engine, "author": "Ada",
                                        "paper": "letter"}, timeout=120)
    assert r.status_code == 200 and r.headers["content-type"] == "application/pdf"
    text = pdf_text(r.content)
    assert "Ada" in text and "-0.7039" in text
    r = client.post("/v1/report", json={"robot": "assignment2", "format": "pdf",
                                        "pdf_engine": engine, "title": "arm 肘"}, timeout=120)
    assert r.status_code == 422
    assert r.json()["detail"][0]["loc"] == ["body", "title"]
    assert r.json()["detail"][0]["type"] == "unsupported_character"


@needs_pdftotext
def test_api_pdf_without_tex():
    """The server started with a PATH that holds no TeX at all: Typst's PDF by default,
    a 501 naming the engine and what to install for lualatex."""
    with running_server(env={"PATH": str(Path(sys.executable).parent)}) as server:
        r = httpx.post(server.url + "/v1/report", json={"robot": "assignment2",
                                                        "format": "pdf"}, timeout=60)
        assert r.status_code == 200 and r.headers["content-type"] == "application/pdf"
        assert "-0.7039" in pdf_bytes_text(r.content)
        r = httpx.post(server.url + "/v1/report", json={"robot": "assignment2", "format": "pdf",
                                                        "pdf_engine": "lualatex"}, timeout=60)
    assert r.status_code == 501
    detail = r.json()["detail"][0]
    assert detail["loc"] == ["body", "pdf_engine"] and detail["type"] == "pdf_unavailable"
    assert "lualatex is not installed" in detail["msg"] and "apt-get install" in detail["msg"]


VSCODE_PREVIEW = """
import fs from "node:fs";
import MarkdownIt from "markdown-it";
import plugin from "@vscode/markdown-it-katex";
// as VS Code's markdown-math extension configures it
const md = new MarkdownIt({ html: true });
md.use(plugin.default ?? plugin, { enableFencedBlocks: true, globalGroup: true });
const html = md.render(fs.readFileSync(process.argv[2], "utf8"));
const count = (re) => (html.match(re) || []).length;
console.log(JSON.stringify({ display: count(/class="katex-display"/g),
  katex: count(/class="katex"/g), errors: count(/katex-error/g),
  code: count(/language-math/g), raw: count(/\\$`/g) }));
"""


def test_vs_code_preview_renders_every_formula(markdown_report, tmp_path_factory):
    """VS Code's own math plugin (@vscode/markdown-it-katex, from npm), as VS Code sets it."""
    work = npm_install(tmp_path_factory.mktemp("vscode"), "@vscode/markdown-it-katex@1",
                       "markdown-it@14")
    (work / "render.mjs").write_text(VSCODE_PREVIEW)
    result = subprocess.run(["node", "render.mjs", str(markdown_report)], cwd=work,
                            capture_output=True, text=True, timeout=60, check=True)
    counts = json.loads(result.stdout)
    assert counts["display"] == 2 * 7 + 2 + 3 and counts["errors"] == 0
    assert counts["katex"] - counts["display"] >= 10  # inline formulas
    assert counts["code"] == 0 and counts["raw"] == 0


# ---- text no format can print ---------------------------------------------------------------

CONTROL = [chr(c) for c in [*range(0x00, 0x09), 0x0B, 0x0C, *range(0x0E, 0x20), 0x7F]]


@pytest.mark.parametrize("fmt", ["markdown", "latex", "pdf"])
def test_control_characters_are_a_named_422(client, fmt):
    """The control characters that the escape tables let through (U+0000-0008, 000B, 000C,
    000E-001F, 007F: 30), in a title and in a frame name: each a 422 naming the field."""
    for character in CONTROL:
        r = client.post("/v1/report", json={"robot": "assignment2", "format": fmt,
                                            "title": f"arm {character} 1"})
        assert r.status_code == 422, (hex(ord(character)), r.text)
        detail = r.json()["detail"][0]
        assert detail["loc"] == ["body", "title"] and detail["type"] == "unsupported_character"
        assert f"U+{ord(character):04X}" in detail["msg"] and "title" in detail["msg"]
    links = [{"transform": np.eye(4).tolist(), "joint": "revolute", "name": "elbow\x1f"}]
    r = client.post("/v1/report", json={"chain": {"links": links}, "q": [0.0], "format": fmt})
    assert r.status_code == 422 and r.json()["detail"][0]["loc"] == ["body", "chain"], r.text


def test_tabs_and_line_breaks_print_as_spaces():
    request = ReportInput(chain=ARM.chain, q=ARM.q, title="two\tlines\nof title")
    assert "two lines of title" in " ".join(pdf_bytes_text(pdf.report_pdf(
        build_context(request), fields=user_text(request))).split())


@needs_tex
def test_a_failed_tex_run_is_its_own_error():
    with pytest.raises(PdfError, match="lualatex failed") as caught:
        lualatex.compile_pdf(r"\documentclass{article}\begin{document}\undefinedmacro"
                             r"\end{document}")
    assert not isinstance(caught.value, MissingCharacterError)
