"""The report: the assignment's numbers and sentences, escaping, templates, PDF, CLI and API."""

from __future__ import annotations

import json
import os
import re
import shutil
import subprocess
import sys
import unicodedata

import jinja2
import jinja2.meta
import numpy as np
import pytest

import kinematics as K
from service.reports import lualatex, pdf
from service.reports.context import ReportInput, build_context
from service.reports.engines import EngineMissingError
from service.reports.filters import escape_latex, escape_markdown, number
from service.reports.prose import plain
from service.reports.render import (
    figure_svgs,
    latex_environment,
    markdown_environment,
    render,
)

from ..reference import PRINTED_5T3, PRINTED_UPDATED, PRINTED_bTe

ARM = K.assignment_arm()
HAVE_TEX = shutil.which("lualatex") is not None and shutil.which("pdftotext") is not None
needs_tex = pytest.mark.skipif(
    not HAVE_TEX and os.environ.get("CI") != "true",  # in CI a missing TeX is a failure
    reason="lualatex/pdftotext not installed (bash .ci/system-packages installs them)",
)
needs_pdftotext = pytest.mark.skipif(
    shutil.which("pdftotext") is None and os.environ.get("CI") != "true",
    reason="pdftotext not installed (Debian: poppler-utils)",
)
# Both PDF engines: Typst needs nothing installed; LuaLaTeX needs TeX Live.
ENGINES = [pytest.param("typst", marks=needs_pdftotext), pytest.param("lualatex", marks=needs_tex)]


@pytest.fixture(scope="module")
def context():
    return build_context(ReportInput(chain=ARM.chain, q=ARM.q))


def printed(matrix) -> list[str]:
    return [f"{v:.4f}".replace("-0.0000", "0.0000") for row in matrix for v in row]


def entries_in_order(text: str, values: list[str]) -> bool:
    pattern = r"[\s&|$\\,;]*".join(re.escape(v) for v in values)
    return re.search(pattern, text) is not None


def visible(fmt: str, text: str) -> str:
    """The words of a rendered report without its math delimiters and escapes, spaces
    folded: ``The $x$-axis`` (LaTeX), ``The $`x`$-axis`` (Markdown) and ``The $x$\\-axis``
    (Typst) all read ``The x-axis``."""
    if fmt == "latex":
        text = text.replace(r"\allowbreak", "").replace("$", "")
    elif fmt == "markdown":
        text = text.replace("$`", "").replace("`$", "")
    else:
        text = re.sub(r"\\(.)", r"\1", text.replace("$", "")).replace("\u2212", "-")
    return " ".join(text.split())


@pytest.mark.parametrize("fmt", ["markdown", "latex", "typst"])
def test_report_holds_the_assignment_numbers(context, fmt):
    text = render(fmt, context)
    assert entries_in_order(text, printed(PRINTED_bTe))
    assert entries_in_order(text, printed(PRINTED_5T3))
    for matrix in PRINTED_UPDATED:
        assert entries_in_order(text, printed(matrix))
    assert "-0.0000" not in text


# Sentences of the assignment's section 2.1.2, as it prints them.
ASSIGNMENT_SENTENCES = [
    "The x-axis of frame 2 is aligned with the positive z-axis of frame 1.",
    "The y-axis of frame 2 is aligned with the positive x-axis of frame 1.",
    "The y-axis of frame 3 is aligned with the negative y-axis of frame 2.",
    "The x-axis of frame 6 is aligned with the negative x-axis of frame 5.",
]
# For 4T5_0 the assignment reads the rows instead of the columns ("the y-axis of frame 5 is
# aligned with the negative x-axis of frame 4"). Its columns, read by hand from the printed
# matrix [[0, 0, 1], [-1, 0, 0], [0, -1, 0]], say:
CORRECTED_SENTENCES = [
    "The x-axis of frame 5 is aligned with the negative y-axis of frame 4.",
    "The y-axis of frame 5 is aligned with the negative z-axis of frame 4.",
    "The z-axis of frame 5 is aligned with the positive x-axis of frame 4.",
]


@pytest.mark.parametrize("fmt", ["markdown", "latex", "typst"])
def test_report_writes_the_assignment_sentences(context, fmt):
    text = visible(fmt, render(fmt, context))
    for sentence in ASSIGNMENT_SENTENCES + CORRECTED_SENTENCES:
        assert sentence in text
    for axis, link, parent, metres in (("z", 2, 1, "0.110"), ("x", 3, 2, "0.100"),
                                       ("z", 4, 3, "0.325"), ("x", 5, 4, "0.095"),
                                       ("z", 7, 6, "0.355")):
        assert (f"The translation is along the {axis}-axis of frame {parent} by {metres} m."
                in text), link


def test_general_statement_when_axes_are_not_aligned():
    T = K.transform_from(K.rotation_z(np.pi / 4), [0.1, 0.2, 0.0])
    chain = K.Chain.from_transforms([T], [0])
    context = build_context(ReportInput(chain=chain, q=[0.0]))
    sentences = [plain(sentence) for sentence in context["links"][0]["sentences"]]
    assert sentences == [
        "The x-axis of frame 1 points along (0.7071, 0.7071, 0.0000) in the base frame.",
        "The y-axis of frame 1 points along (\u22120.7071, 0.7071, 0.0000) in the base frame.",
        "The z-axis of frame 1 is aligned with the positive z-axis of the base frame.",
        "The origin of frame 1 is at (0.100, 0.200, 0.000) m in the base frame.",
    ]


def test_joint_values_and_types_are_named(context):
    text = render("markdown", context)
    assert "revolute, $`q_{1}`$ = $`0.7854`$ rad ($`45.00^\\circ`$)" in text
    assert "prismatic, $`q_{6}`$ = $`0.150`$ m" in text


def test_jacobian_section_is_labelled_and_checked(context):
    text = render("markdown", context)
    assert "| $`\\omega_x`$ |" in text and "| $`v_z`$ |" in text and "| $`q_{7}`$ |" in text
    scientific = r"\$`([0-9.]+) \\times 10\^\{(-?[0-9]+)\}`\$"
    match = re.search(r"finite-difference Jacobian of the forward\s+kinematics \(step "
                      r"\$`10\^\{-6\}`\$\) is " + scientific + r", against a tolerance of\s+"
                      + scientific, text)
    assert match, text
    fd_error = float(match.group(1)) * 10.0 ** int(match.group(2))
    tolerance = float(match.group(3)) * 10.0 ** int(match.group(4))
    assert fd_error < 1e-8
    assert tolerance == pytest.approx(1e-7 * 1.335, rel=0.05)  # reach by hand
    assert "**pass**" in text


@pytest.mark.parametrize(("raw", "escaped"), [
    ("plain", "plain"),
    ("a_b", r"a\_b"),
    ("50% & $5 #1", r"50\% \& \$5 \#1"),
    ("{x}", r"\{x\}"),
    ("\\input{/etc/passwd}", r"\textbackslash{}input\{/etc/passwd\}"),
    ("~^", r"\textasciitilde{}\textasciicircum{}"),
    ("<a|b>", r"\textless{}a\textbar{}b\textgreater{}"),
    ("two\nlines", "two lines"),
    ("[0.5] arm]", "{[}0.5{]} arm{]}"),  # after \\ a bare [ opens its optional length
])
def test_escape_latex_table(raw, escaped):
    assert escape_latex(raw) == escaped


@pytest.mark.parametrize(("raw", "escaped"), [
    ("plain name", "plain name"),
    ("*bold*", r"\*bold\*"),
    ("<script>", "&lt;script&gt;"),
    ("[x](http://e)", r"\[x\](http://e)"),
    ("a|b", r"a\|b"),
    ("$x$", r"\$x\$"),
])
def test_escape_markdown_table(raw, escaped):
    assert escape_markdown(raw) == escaped


@pytest.mark.parametrize(("value", "text"), [(-0.0, "0.0000"), (-1e-9, "0.0000"),
                                             (-0.00005, "-0.0001"), (0.70710678, "0.7071")])
def test_number_format(value, text):
    assert number(value) == text


def context_variables(env: jinja2.Environment, name: str) -> set[str]:
    source = env.loader.get_source(env, name)[0]
    return jinja2.meta.find_undeclared_variables(env.parse(source))


def test_every_template_variable_is_defined(context):
    for env, name, extra in ((latex_environment(), "report.tex.jinja", set()),
                             (markdown_environment(), "report.md.jinja", {"figure_hrefs"}),
                             (markdown_environment(), "figure.svg.jinja", {"panels"})):
        missing = context_variables(env, name) - set(context) - set(env.globals) - extra
        assert not missing, (name, missing)


def test_undefined_variables_are_errors(context):
    broken = {k: v for k, v in context.items() if k != "bTe"}
    with pytest.raises(jinja2.UndefinedError):
        render("latex", broken)
    with pytest.raises(jinja2.UndefinedError):
        render("markdown", broken)


def test_latex_delimiters_leave_tex_alone():
    env = latex_environment()
    assert env.block_start_string == "<%" and env.variable_start_string == "<%="
    assert env.comment_start_string == "<#"
    assert env.from_string(r"\frac{a}{b} {{ x }} {% raw %} <%= 1 + 1 %>").render() == \
        r"\frac{a}{b} {{ x }} {% raw %} 2"


def test_tikz_and_svg_draw_the_same_figure(context):
    """Every axis arrow of every view, in the LaTeX and in the SVG, at the same place."""
    tex = render("latex", context)
    for name, svg in figure_svgs(context).items():
        panels = context["figures"][name]
        for panel in panels:
            for s in panel.axes:
                assert (f"\\draw[->, color={s.colour}, line width=0.6pt] ({s.x0}, {s.y0}) -- "
                        f"({s.x1}, {s.y1});") in tex
                assert (f'<line class="axis" x1="{s.x0}" y1="{panel.svg_y(s.y0)}" '
                        f'x2="{s.x1}" y2="{panel.svg_y(s.y1)}"') in svg
        drawn = sum(len(p.axes) for p in panels)
        assert svg.count('class="axis"') == drawn and drawn >= 3 * (ARM.chain.n_links + 1) * 3


@pytest.mark.parametrize("figure", ["zero", "q"])
def test_every_view_is_a_projection_of_the_frames(context, figure):
    """Without the code's own projection: in each view, the 2-D axis arrows fit one linear
    map M of the frames' 3-D axes (from bTk), M has orthogonal rows of equal length (an
    orthographic view), and the 2-D origins are the same map of the 3-D origins."""
    q = ARM.q if figure == "q" else np.zeros(7)
    poses = K.base_transforms(ARM.chain, q)
    for panel in context["figures"][figure]:
        D = np.array([poses[s.frame, :3, s.axis] for s in panel.axes])
        V = np.array([(s.x1 - s.x0, s.y1 - s.y0) for s in panel.axes])
        Mt, *_ = np.linalg.lstsq(D, V, rcond=None)  # V ≈ D @ Mᵀ
        np.testing.assert_allclose(D @ Mt, V, atol=5e-3)  # coordinates are rounded to 1e-3
        MMt = Mt.T @ Mt
        scale2 = np.trace(MMt) / 2
        np.testing.assert_allclose(MMt, scale2 * np.eye(2), atol=2e-3 * scale2)
        pts = np.array(panel.origins)
        projected = poses[:, :3, 3] @ Mt
        X = np.column_stack([projected.ravel(), np.tile(np.eye(2), (len(pts), 1))])
        coef, *_ = np.linalg.lstsq(X, pts.ravel(), rcond=None)
        np.testing.assert_allclose(X @ coef, pts.ravel(), atol=5e-3)
        up = {"front": 2, "side": 2, "top": 1, "isometric": 2}[panel.view]  # world axis up
        assert Mt[up, 1] > 0 and abs(Mt[up, 0]) < 1e-3 * np.sqrt(scale2), panel.view


def tool_chain(n_links: int) -> K.Chain:
    rng = np.random.default_rng(n_links)
    links = []
    for j in range(n_links):
        T = K.transform_from(K.rotation_x(rng.choice([-np.pi / 2, 0, np.pi / 2])),
                             rng.uniform(0, 0.2, size=3))
        links.append(K.Link(T, "prismatic" if j % 4 == 3 else "revolute", name=f"L{j + 1}"))
    tool = K.transform_from(K.rotation_from_ypr(0, 0, np.pi / 10), [0.2, 0, 0])
    links.append(K.Link(tool, "fixed", name="t"))
    return K.Chain(links=tuple(links), name=f"{n_links}-joint arm with tool")


@pytest.mark.parametrize("chain", [
    K.Chain.from_transforms([np.eye(4), K.transform_from(K.rotation_x(np.pi / 2), [0, 0, 0.3]),
                             K.transform_from(np.eye(3), [0.25, 0, 0])], [0, 0, 1],
                            name="3-link arm"),
    tool_chain(11),
], ids=["3-link", "12-link-with-tool"])
def test_other_chains_render(chain):
    q = np.linspace(-0.5, 0.5, chain.dof)
    context = build_context(ReportInput(chain=chain, q=q))
    for fmt in ("markdown", "latex", "typst"):
        text = render(fmt, context)
        assert chain.name in visible(fmt, text)
        assert entries_in_order(text, printed(K.transform_wrt_base(chain, q, chain.n_links)))


def pdf_bytes_text(data: bytes) -> str:
    """pdftotext's text of a PDF, math letters folded to ASCII (NFKC), minus signs as '-'."""
    assert data.startswith(b"%PDF")
    result = subprocess.run(["pdftotext", "-", "-"], input=data, capture_output=True,
                            check=True)
    text = unicodedata.normalize("NFKC", result.stdout.decode())
    return text.replace("\u2212", "-")


def pdf_text(context, engine: str) -> str:
    return pdf_bytes_text(pdf.report_pdf(context, engine=engine))


@pytest.mark.parametrize("engine", ENGINES)
def test_pdf_contains_bTe(context, engine):
    text = pdf_text(context, engine)
    for value in printed(PRINTED_bTe)[:12]:
        assert value in text
    assert "0.2298" in text and "-0.3248" in text  # 5T3


@pytest.mark.parametrize("engine", ENGINES)
@pytest.mark.parametrize("n_links", [3, 12])
def test_pdf_of_other_chains(n_links, engine):
    chain = tool_chain(n_links - 1)
    q = np.linspace(-0.5, 0.5, chain.dof)
    text = pdf_text(build_context(ReportInput(chain=chain, q=q)), engine)
    assert f"{n_links - 1}-joint arm with tool" in text


@pytest.mark.parametrize("engine", ENGINES)
@pytest.mark.parametrize("name", [r"\input{/etc/passwd}", r"\write18{touch /tmp/pwned}",
                                  r"$\alpha$ & 100% #1 _x_ ~^", '#read("/etc/passwd")',
                                  "// not a comment */ = heading", "@fig-zero <label> *b* `raw`"])
def test_hostile_names_print_literally(name, engine, tmp_path):
    links = [K.Link(K.transform_from(np.eye(3), [0, 0, 0.2]), "revolute", name=name),
             K.Link(K.transform_from(np.eye(3), [0.2, 0, 0]), "revolute")]
    chain = K.Chain(links=tuple(links), name=name)
    text = pdf_text(build_context(ReportInput(chain=chain, q=[0.1, 0.2])), engine)
    assert " ".join(name.split()) in " ".join(text.split())
    assert "root:" not in text
    assert not os.path.exists("/tmp/pwned")


def test_missing_tex_engine_says_what_to_install(monkeypatch):
    monkeypatch.setattr(lualatex.shutil, "which", lambda name: None)
    with pytest.raises(EngineMissingError,
                       match=r"lualatex is not installed.*apt-get install texlive-luatex"):
        lualatex.compile_pdf(r"\documentclass{article}\begin{document}x\end{document}")


def run_cli(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "service.reports", *args],
                          capture_output=True, text=True, cwd=cwd, check=False)


def test_cli_markdown_to_stdout():
    result = run_cli()
    assert result.returncode == 0, result.stderr
    assert entries_in_order(result.stdout, printed(PRINTED_bTe))
    assert "<svg" not in result.stdout  # GitHub strips inline SVG: data URIs instead
    assert result.stdout.count("](data:image/svg+xml;base64,") == 2


def test_cli_markdown_file_with_svgs_beside(tmp_path):
    out = tmp_path / "arm.md"
    assert run_cli("--output", str(out)).returncode == 0
    text = out.read_text()
    assert "![Figure 1: the frames at the zero configuration](arm-zero.svg)" in text
    assert "![Figure 2: the frames at the configuration q](arm-q.svg)" in text
    for name in ("zero", "q"):
        assert (tmp_path / f"arm-{name}.svg").read_text().startswith("<svg")


def test_cli_chain_file_and_q_override(tmp_path):
    body = {"chain": {**K.chain_to_dict(ARM.chain), "name": "My arm"}, "q": [0.0] * 7}
    path = tmp_path / "request.json"
    path.write_text(json.dumps(body))
    result = run_cli("--chain", str(path), "--format", "latex", "--q", json.dumps(ARM.q.tolist()),
                     "--frame", "2", "--wrt", "6")
    assert result.returncode == 0, result.stderr
    assert "My arm" in result.stdout
    expected = K.transform(ARM.chain, ARM.q, "2", wrt="6")
    assert entries_in_order(result.stdout, printed(expected))


def test_cli_errors(tmp_path):
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps({"links": [{"transform": [[1, 0, 0, 0], [0, 2, 0, 0],
                                                        [0, 0, 1, 0], [0, 0, 0, 1]]}]}))
    result = run_cli("--chain", str(bad), "--q", "0")
    assert result.returncode == 2 and "link 1: rotation block is not orthonormal" in result.stderr
    two = tmp_path / "two.json"
    two.write_text(json.dumps({**K.chain_to_dict(ARM.chain), "dh": {"rows": [
        {"a": 0, "alpha": 0, "d": 0, "theta": 0}]}}))
    result = run_cli("--chain", str(two), "--q", "0")
    assert result.returncode == 2
    assert ": a chain has exactly one of 'links'" in result.stderr, result.stderr
    result = run_cli("--q", "1, 2")
    assert result.returncode == 2 and "7 moving joints" in result.stderr
    good = tmp_path / "good.json"
    good.write_text(json.dumps(K.chain_to_dict(ARM.chain)))
    result = run_cli("--chain", str(good))
    assert result.returncode == 2 and "no q" in result.stderr


@pytest.mark.parametrize("engine", ENGINES)
def test_cli_pdf(tmp_path, engine):
    out = tmp_path / "report.pdf"
    result = run_cli("--format", "pdf", "--pdf-engine", engine, "--output", str(out))
    assert result.returncode == 0, result.stderr
    text = pdf_bytes_text(out.read_bytes())
    assert all(value in text for value in printed(PRINTED_bTe)[:12])


def test_api_report_is_the_cli_report(client):
    r = client.post("/v1/report", json={"robot": "assignment2"})
    assert r.status_code == 200 and r.headers["content-type"].startswith("text/markdown")
    assert r.text == run_cli().stdout
    r = client.post("/v1/report", json={"robot": "assignment2", "format": "latex"})
    assert r.headers["content-type"] == "application/x-latex"
    assert r.text == run_cli("--format", "latex").stdout


def test_api_report_errors(client):
    r = client.post("/v1/report", json={"robot": "assignment2", "wrt": "zz"})
    assert r.status_code == 422 and r.json()["detail"][0]["loc"] == ["body", "wrt"]
    r = client.post("/v1/report", json={"robot": "assignment2", "q": [ARM.q.tolist()] * 2})
    assert r.status_code == 422 and "one configuration" in r.json()["detail"][0]["msg"]


def test_cli_frames_by_index_as_over_http(tmp_path, client):
    result = run_cli("--format", "latex", "--wrt", "0", "--frame", "7")
    assert result.returncode == 0, result.stderr
    over_http = client.post("/v1/report", json={"robot": "assignment2", "format": "latex",
                                                "wrt": 0, "frame": 7})
    assert result.stdout == over_http.text


def test_cli_refuses_a_folder_as_output(tmp_path):
    result = run_cli("--output", str(tmp_path))
    assert result.returncode == 2 and "is a folder" in result.stderr


@pytest.mark.parametrize("fmt, written", [
    ("markdown", ["notes.md", "notes-zero.svg", "notes-q.svg"]),
    ("latex", ["notes.tex"]),
    ("pdf", ["notes.pdf"]),
])
def test_cli_runs_twice_overwriting_every_file_it_writes(tmp_path, fmt, written):
    """One rule for every file a command writes: it is overwritten (the README's command
    runs twice), and each one is named on stderr."""
    notes = tmp_path / written[0]
    for path in written:
        (tmp_path / path).write_text("stale")
    for _ in range(2):
        result = run_cli("--format", fmt, "--output", str(notes))
        assert result.returncode == 0, result.stderr
        assert sorted(result.stderr.split()) == sorted(["wrote"] * len(written)
                                                       + [str(tmp_path / p) for p in written])
    assert all((tmp_path / path).read_bytes() != b"stale" for path in written)
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(written)
