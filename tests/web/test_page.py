"""The web page in a real browser: headless Chromium (Debian's) driven by Playwright, against
the real server on 127.0.0.1. The page's numbers are read back from the page and compared
with the assignment's printed matrices and with finite differences of the forward
kinematics; no request may leave the server."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
from collections.abc import Iterator
from pathlib import Path

import httpx
import numpy as np
import pytest

import kinematics as K
from tests.reference import PRINTED_5T3, TOL, PRINTED_bTe
from tests.service.server import Server, running_server

ROOT = Path(__file__).resolve().parents[2]
ARTIFACTS = Path(os.environ.get("KINEMATICS_TEST_ARTIFACTS", ROOT / "build" / "test-artifacts"))
CHROMIUM = shutil.which("chromium") or "/usr/bin/chromium"
# As the machine's notes advise: no background traffic, software WebGL.
ARGS = ["--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
        "--disable-background-networking", "--disable-component-update", "--disable-sync",
        "--use-angle=swiftshader", "--enable-unsafe-swiftshader"]
ARM = K.assignment_arm()
Q_DEGREES = [45, -45, 0, -45, 0, 0.15, 45]  # the assignment's q (q6 in metres)

playwright_api = pytest.importorskip("playwright.sync_api")
pytestmark = pytest.mark.skipif(not Path(CHROMIUM).exists() and os.environ.get("CI") != "true",
                                reason="chromium missing: bash .ci/system-packages installs it")


@pytest.fixture(scope="module")
def server() -> Iterator[Server]:
    with running_server() as running:
        yield running


@pytest.fixture(scope="module")
def browser() -> Iterator:
    with playwright_api.sync_playwright() as p:
        chromium = p.chromium.launch(executable_path=CHROMIUM, args=ARGS)
        try:
            yield chromium
        finally:
            chromium.close()


@pytest.fixture
def page(browser, server):
    """The page, loaded, with every request it made recorded in ``page.requests``."""
    context = browser.new_context(viewport={"width": 1400, "height": 1000},
                                  accept_downloads=True)
    page = context.new_page()
    page.requests = []
    page.errors = []
    page.on("request", lambda request: page.requests.append(request.url))
    page.on("pageerror", lambda error: page.errors.append(str(error)))
    try:
        page.goto(server.url + "/")
        page.wait_for_selector("body[data-ready=true]", timeout=30_000)
        settle(page)
        yield page
    finally:
        context.close()
    assert not page.errors, page.errors


def settle(page) -> None:
    """Wait until the page shows the answer to its latest request."""
    page.wait_for_function("!document.body.dataset.pending", timeout=30_000)


def matrix(page, selector: str) -> np.ndarray:
    rows = page.eval_on_selector_all(
        f"{selector} tr", "rows => rows.map(r => [...r.cells].filter(c => c.tagName === 'TD')"
        ".map(c => Number(c.textContent))).filter(r => r.length)")
    return np.array(rows)


def set_q(page, values) -> None:
    for k, value in enumerate(values):
        page.fill(f"#qn-{k}", str(value))
        page.dispatch_event(f"#qn-{k}", "change")
    settle(page)


def frame_labels(page) -> list[str]:
    return page.eval_on_selector_all(".frame-label", "els => els.map(e => e.textContent)")


def off_server(page, server) -> list[str]:
    return [url for url in page.requests
            if not url.startswith((server.url, "data:", "blob:"))]


def test_assignment_arm_at_its_q_shows_the_printed_matrices(page, server):
    page.select_option("#robot", "assignment2")
    settle(page)
    page.click("#zero-q")
    settle(page)
    # by hand: at q = 0 the arm stands straight up, its offsets (section 2.1.2) summed
    height = 0.105 + 0.110 + 0.100 + 0.325 + 0.095 + 0.095 + 0.355
    np.testing.assert_allclose(matrix(page, "#bTe")[:3, 3], [0, 0, height], atol=TOL)
    page.click("#robot-q")  # the robot's own q is the assignment's
    settle(page)
    np.testing.assert_allclose(matrix(page, "#bTe"), PRINTED_bTe, atol=TOL)
    page.click("#zero-q")
    set_q(page, Q_DEGREES)
    np.testing.assert_allclose(matrix(page, "#bTe"), PRINTED_bTe, atol=TOL)
    page.select_option("#frame-a", "5")
    page.select_option("#frame-c", "3")
    settle(page)
    np.testing.assert_allclose(matrix(page, "#aTc"), PRINTED_5T3, atol=TOL)
    J = matrix(page, "#jacobian")
    np.testing.assert_allclose(J, K.numerical_jacobian(ARM.chain, ARM.q), atol=TOL)
    headers = page.eval_on_selector_all("#jacobian th", "els => els.map(e => e.textContent)")
    assert headers[1:8] == list(ARM.chain.joint_names)
    assert {"wx", "wy", "wz", "vx", "vy", "vz"} <= set(headers)
    page.select_option("#jac-rows", "linear_first")
    settle(page)
    np.testing.assert_allclose(matrix(page, "#jacobian")[:3], J[3:], atol=TOL)
    rank = page.text_content('#analysis dd[data-term="rank"]')
    assert rank.startswith("6 of 6")
    page.click("#zero-q")
    settle(page)
    assert page.text_content('#analysis dd[data-term="rank"]').startswith("4 of 6 (singular)")


def test_the_3d_view_draws_every_frame(page, server):
    set_q(page, Q_DEGREES)
    assert frame_labels(page) == list(ARM.chain.frame_names)
    ARTIFACTS.mkdir(parents=True, exist_ok=True)
    page.locator("#view").screenshot(path=str(ARTIFACTS / "view-assignment2-q.png"))
    spread = page.evaluate("""() => {
        const canvas = document.querySelector('#view canvas');
        const copy = document.createElement('canvas');
        copy.width = canvas.width; copy.height = canvas.height;
        const ctx = copy.getContext('2d');
        ctx.drawImage(canvas, 0, 0);
        const data = ctx.getImageData(0, 0, copy.width, copy.height).data;
        let sum = 0, sum2 = 0, n = 0;
        for (let i = 0; i < data.length; i += 16) {
            const v = (data[i] + data[i + 1] + data[i + 2]) / 3;
            sum += v; sum2 += v * v; n += 1;
        }
        const mean = sum / n;
        return {variance: sum2 / n - mean * mean, coloured: [...Array(data.length / 4).keys()]
            .filter(i => data[4 * i] > 150 && data[4 * i + 1] < 90 && data[4 * i + 2] < 90)
            .length};
    }""")
    assert spread["variance"] > 20  # not a blank canvas
    assert spread["coloured"] > 20  # red x-axes drawn
    for view in ("front", "side", "top", "perspective"):
        page.click(f'[data-view="{view}"]')
        assert page.get_attribute(f'[data-view="{view}"]', "aria-pressed") == "true"
    page.hover('#frames tr[data-frame="3"]')
    assert page.eval_on_selector_all(".frame-label.highlight",
                                     "els => els.map(e => e.textContent)") == ["3"]


DH_TEXT = """# a alpha d theta joint
0    1.5708  0.3  0  R
0.4  0       0    0  R
0.3  0       0    0  P
"""
URDF = """<robot name="two">
  <link name="base"/><link name="upper"/><link name="fore"/>
  <joint name="shoulder" type="revolute"><parent link="base"/><child link="upper"/>
    <origin xyz="0 0 0.3"/><axis xyz="0 1 0"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
  <joint name="elbow" type="continuous"><parent link="upper"/><child link="fore"/>
    <origin xyz="0.4 0 0"/><axis xyz="0 1 0"/></joint>
</robot>"""


@pytest.mark.parametrize("fmt, text, chain", [
    ("dh", DH_TEXT, {"dh": {"rows": [
        {"a": 0, "alpha": 1.5708, "d": 0.3, "theta": 0, "joint": "revolute"},
        {"a": 0.4, "alpha": 0, "d": 0, "theta": 0, "joint": "revolute"},
        {"a": 0.3, "alpha": 0, "d": 0, "theta": 0, "joint": "prismatic"}]}}),
    ("urdf", URDF, {"urdf": URDF}),
])
def test_pasted_chains_show_their_frames(page, server, fmt, text, chain):
    expected = httpx.post(server.url + "/v1/chain", json={"chain": chain}).json()
    page.select_option("#chain-format", fmt)
    page.fill("#chain-text", text)
    page.click("#use-chain")
    settle(page)
    assert frame_labels(page) == expected["frames"]
    assert page.locator(".joint").count() == len(expected["joints"])
    q = [0.3] * len(expected["joints"])
    answer = httpx.post(server.url + "/v1/geometry", json={"chain": chain, "q": q,
                                                          "frames": ["e"]}).json()
    shown = [0.3 * 180 / np.pi if kind == "revolute" else 0.3
             for kind in expected["joint_types"]]
    set_q(page, shown)
    np.testing.assert_allclose(matrix(page, "#bTe"), answer["base_transforms"][0], atol=TOL)
    if fmt == "urdf":  # the shoulder's limits bound its slider (degrees)
        assert float(page.get_attribute("#q-0", "max")) == pytest.approx(np.degrees(1))


@pytest.mark.parametrize("form", ["urdf", "mjcf"])
def test_an_uploaded_robot_file_is_used(page, server, tmp_path, form):
    text = URDF if form == "urdf" else httpx.get(server.url + "/v1/robots/ur5/mjcf").text
    expected = httpx.post(server.url + "/v1/chain", json={"chain": {form: text}}).json()
    path = tmp_path / f"robot.{'urdf' if form == 'urdf' else 'xml'}"
    path.write_text(text)
    page.set_input_files("#chain-file", str(path))
    page.wait_for_function(f"document.querySelectorAll('.frame-label').length === "
                           f"{len(expected['frames'])}")
    settle(page)
    assert page.input_value("#chain-format") == form
    assert frame_labels(page) == expected["frames"]


def test_a_broken_chain_shows_the_error_at_its_field(page):
    broken = {"links": [{"transform": [[1, 0, 0, 0], [0, 2, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]],
                         "joint": "revolute"}]}
    page.select_option("#chain-format", "course")
    page.fill("#chain-text", json.dumps(broken))
    page.click("#use-chain")
    page.wait_for_selector("#chain-error:not([hidden])")
    error = page.text_content("#chain-error")
    assert "chain.links.0" in error and "orthonormal" in error
    page.fill("#chain-text", "{not json")
    page.click("#use-chain")
    page.wait_for_selector("#chain-error:not([hidden])")
    assert page.text_content("#chain-error").startswith("chain: ")
    assert frame_labels(page) == list(ARM.chain.frame_names)  # the last good chain stays


def download_report(page, fmt: str, path: Path) -> Path:
    """The report the page's button downloads at the assignment's q, saved to ``path``."""
    set_q(page, Q_DEGREES)
    page.select_option("#report-format", fmt)
    with page.expect_download() as download:
        page.click("#download-report")
    download.value.save_as(path)
    return path


def test_download_the_markdown_report(page, tmp_path):
    text = download_report(page, "markdown", tmp_path / "report.md").read_text()
    assert "{}^{b}_{e}T = \\begin{bmatrix}" in text
    assert "-0.5000 & -0.5000 & -0.7071 & -0.7039" in text


def test_download_the_pdf_report(page, tmp_path):
    """The page's PDF is Typst's: no TeX on the server is needed."""
    path = download_report(page, "pdf", tmp_path / "report.pdf")
    assert path.read_bytes().startswith(b"%PDF")
    text = subprocess.run(["pdftotext", str(path), "-"], capture_output=True, text=True,
                          check=True, timeout=60).stdout.replace("\u2212", "-")
    assert "-0.7039" in text and "0.5155" in text  # bTe as the assignment prints it


def type_goal(page, position, ypr_degrees=(0, 0, 0)) -> None:
    for field, value in zip(["x", "y", "z", "yaw", "pitch", "roll"], [*position, *ypr_degrees],
                            strict=True):
        page.fill(f"#ik-{field}", str(value))


def test_the_arm_follows_a_typed_goal_within_its_limits(page):
    """A goal made here from a q within the arm's limits, typed as position and yaw-pitch-roll:
    the page's own bTe then shows that goal."""
    q = np.array([0.3, -0.4, 0.5, -0.6, 0.7, 0.1, -0.8])
    T = K.transform_wrt_base(ARM.chain, q, "e")
    ypr = np.degrees(K.ypr_from_rotation(T[:3, :3]))
    type_goal(page, T[:3, 3].round(6), ypr.round(6))
    page.click("#ik-solve")
    page.wait_for_selector("#ik-status.correct")
    settle(page)
    assert page.text_content("#ik-status").startswith("Reached")
    np.testing.assert_allclose(matrix(page, "#bTe"), T, atol=2e-4)  # shown to 4 decimals


def test_an_unreachable_goal_is_shown_as_such(page):
    type_goal(page, [5, 5, 5])
    page.click("#ik-solve")
    page.wait_for_selector("#ik-status.wrong")
    assert page.text_content("#ik-status").startswith("Unreachable: the goal is")


def test_dragging_the_target_moves_the_arm(page):
    set_q(page, Q_DEGREES)
    before = matrix(page, "#bTe")
    page.check("#ik-position-only")
    page.check("#ik-drag")  # the target appears at the end-effector
    page.locator("#view").scroll_into_view_if_needed()
    where = page.evaluate("window.kinematicsScene.targetOnScreen()")
    page.mouse.move(where["x"], where["y"])
    page.mouse.down()
    for step in range(1, 11):  # a drag of 40 px, in bounded steps
        page.mouse.move(where["x"] - 4 * step, where["y"] + 2 * step)
    page.mouse.up()
    page.wait_for_selector("#ik-status.correct", timeout=30_000)
    settle(page)
    after = matrix(page, "#bTe")
    typed = [float(page.input_value(f"#ik-{axis}")) for axis in "xyz"]
    assert np.linalg.norm(after[:3, 3] - before[:3, 3]) > 0.01  # the arm moved …
    np.testing.assert_allclose(after[:3, 3], typed, atol=2e-4)  # … to the dragged target


BTE_AS_MATLAB_PRINTS = """bTe =

   -0.5000   -0.5000   -0.7071   -0.7039
    0.5000    0.5000   -0.7071   -0.7039
    0.7071   -0.7071         0    0.5155
         0         0         0    1.0000
"""


def test_a_trajectory_is_played_and_plotted(page):
    """From the assignment's q to another: the plot draws every joint's q(t), the arm ends at
    the end's bTe, and the status counts the samples; the straight line too, its end-effector
    at the end's pose."""
    set_q(page, Q_DEGREES)
    page.click("#traj-start")
    end_degrees = [60, -30, 10, -60, 20, 0.2, 30]
    set_q(page, end_degrees)
    end_pose = matrix(page, "#bTe")
    page.click("#traj-end")
    set_q(page, Q_DEGREES)
    for space in ("joint", "cartesian"):
        page.select_option("#traj-space", space)
        page.fill("#traj-duration", "0.5")
        page.click("#traj-play")
        page.wait_for_function("document.body.dataset.playing === undefined "
                               "&& document.querySelectorAll('#traj-plot polyline').length",
                               timeout=30_000)
        settle(page)
        assert page.text_content("#traj-status").startswith("100 samples over 0.50 s."), space
        assert page.eval_on_selector_all("#traj-plot polyline", "ls => ls.length") == 7
        np.testing.assert_allclose(matrix(page, "#bTe"), end_pose, atol=2e-4)
        set_q(page, Q_DEGREES)


def test_the_workspace_map_is_drawn_as_a_point_cloud(page):
    page.fill("#workspace-samples", "20000")
    page.fill("#workspace-voxel", "0.1")
    page.click("#workspace-map")
    page.wait_for_function("document.querySelector('#workspace-status').textContent"
                           ".includes('voxels of')", timeout=60_000)
    reached = int(page.text_content("#workspace-status").split(" voxels")[0].replace(",", ""))
    drawn = page.evaluate("window.kinematicsScene.cloud.geometry.attributes.position.count")
    assert reached == drawn and reached > 100
    reach = page.evaluate("""() => {
      const p = window.kinematicsScene.cloud.geometry.attributes.position.array;
      let r = 0;
      for (let i = 0; i < p.length; i += 3) r = Math.max(r, Math.hypot(p[i], p[i + 1], p[i + 2]));
      return r;
    }""")
    chain = K.assignment_arm().chain  # no point beyond the links' lengths (and a voxel)
    bound = np.linalg.norm(chain.zero_transforms[:, :3, 3], axis=-1).sum() + 0.3 + 0.1 * 1.8
    assert reach <= bound
    page.uncheck("#workspace-shown")
    assert page.evaluate("window.kinematicsScene.cloud.visible") is False


def test_check_my_answers_with_pasted_matlab_output(page):
    set_q(page, Q_DEGREES)
    page.select_option("#check-kind", "transform")
    page.select_option("#check-frame", label="7")
    page.select_option("#check-wrt", label="b")
    page.fill("#check-text", BTE_AS_MATLAB_PRINTS)
    page.click("#check-answer")
    page.wait_for_selector("#check-result .verdict.correct")
    assert page.text_content("#check-result").startswith("Correct: every entry within 5.0e-5")
    # the same matrix with its rotation transposed, by hand: a named mistake
    transposed = np.array(PRINTED_bTe)
    transposed[:3, :3] = transposed[:3, :3].T
    page.fill("#check-text", str(transposed.tolist()))
    page.click("#check-answer")
    page.wait_for_selector("#check-diagnosis")
    assert "(transposed_rotation)" in page.text_content("#check-diagnosis")
    page.fill("#check-text", "bTe =\n 1 2\n 3 x")
    page.click("#check-answer")
    page.wait_for_selector("#check-error:not([hidden])")
    assert "answers.0.value: line 3" in page.text_content("#check-error")
    # the error stands alone: the previous answer's verdict is gone with it
    assert page.text_content("#check-result") == ""


def test_check_my_code_grades_the_uploaded_classes(page, tmp_path):
    from tests.kinematics.grading.octave import needs_grader
    from tests.kinematics.grading.submissions import MISTAKEN

    needs_grader()
    for name, text in MISTAKEN["q_on_wrong_side"][0].items():
        (tmp_path / name).write_text(text)
    page.set_input_files("#grade-files", str(tmp_path / "geometricModel.m"))
    page.click("#grade-code")
    page.wait_for_selector("#grade-methods")
    assert page.text_content("#grade-result .verdict").startswith("Your code is wrong")
    wrong = page.text_content('#grade-methods [data-method="updateDirectGeometry"]')
    assert "q_on_wrong_side" in wrong and "Shown by" in wrong
    assert "not handed in" in page.text_content('#grade-methods [data-method="updateJacobian"]')
    (tmp_path / "notes.m").write_text("x = 1;\n")
    page.set_input_files("#grade-files", str(tmp_path / "notes.m"))
    page.click("#grade-code")
    page.wait_for_selector("#grade-error:not([hidden])")
    assert "files: neither geometricModel.m" in page.text_content("#grade-error")
    assert page.text_content("#grade-result") == ""


def test_keyboard_operates_the_sliders_and_every_control_is_labelled(page):
    before = float(page.input_value("#q-0"))
    page.focus("#q-0")
    page.keyboard.press("ArrowRight")
    settle(page)
    assert float(page.input_value("#q-0")) > before
    assert float(page.input_value("#qn-0")) == pytest.approx(float(page.input_value("#q-0")))
    unlabelled = page.evaluate("""() => [...document.querySelectorAll('input, select, textarea')]
        .filter(e => e.type !== 'radio' || !e.closest('label'))
        .filter(e => !(e.labels && e.labels.length) && !e.getAttribute('aria-label'))
        .map(e => e.id || e.outerHTML)""")
    assert unlabelled == []


def test_nothing_is_fetched_from_another_host(page, server, browser):
    set_q(page, Q_DEGREES)
    assert page.requests and not off_server(page, server)
    for path, ready in (("/docs", ".swagger-ui .info"),):
        other = browser.new_page()
        try:
            other.requests = []
            other.on("request", lambda request, p=other: p.requests.append(request.url))
            other.goto(server.url + path)
            other.wait_for_selector(ready, timeout=30_000)
            assert other.requests and not off_server(other, server), path
        finally:
            other.close()


def test_an_answer_that_arrives_while_a_newer_one_waits_is_not_the_last(page):
    """The page's debounce: q changed while an answer is on its way schedules a newer
    request, and the page stays pending until that one is shown (it was cleared by the
    older answer, and a reader of the page, this suite's ``settle`` too, saw a stale pose:
    CI once read the previous q's bTe)."""
    page.evaluate("""() => {  // hold the next geometry answer until the test releases it
        const real = window.fetch;
        let release;
        window.__held = new Promise(resolve => { release = resolve; });
        window.__release = release;
        let first = true;
        window.fetch = async (...args) => {
            const response = await real(...args);
            if (first && String(args[0]).includes("/v1/geometry")) {
                first = false;
                await window.__held;
            }
            return response;
        };
    }""")
    page.fill("#qn-0", "10")
    page.dispatch_event("#qn-0", "change")
    page.wait_for_function("!!window.__held && document.querySelector('#status')"
                           ".textContent.startsWith('computing')", timeout=10_000)
    page.evaluate("""() => {  // a newer q, then the older answer at once, in one turn
        const box = document.querySelector("#qn-0");
        box.value = "20";
        box.dispatchEvent(new Event("change"));
        window.__release();
    }""")
    settle(page)
    shown = matrix(page, "#bTe")
    q = ARM.q.copy()  # the page's robot at its own q, joint 1 turned to 20°
    q[0] = np.radians(20)
    np.testing.assert_allclose(shown, K.transform_wrt_base(ARM.chain, q, "e"), atol=TOL)


def test_a_first_load_that_fails_leaves_the_page_usable(browser, server):
    """The first chain fails to load (the service answers 503): the error is shown, the page
    is not left pending, a menu changed meanwhile does not leave it pending either, and
    choosing a robot then shows that robot (its bTe, from the library)."""
    context = browser.new_context(viewport={"width": 1400, "height": 1000})
    page = context.new_page()
    errors: list[str] = []
    page.on("pageerror", lambda error: errors.append(str(error)))
    failing = {"on": True}

    def chain(route) -> None:
        if failing["on"]:
            route.fulfill(status=503, content_type="application/json", body=(
                '{"detail":[{"loc":[],"msg":"busy","type":"overloaded"}]}'))
        else:
            route.continue_()

    try:
        page.route("**/v1/chain", chain)
        page.goto(server.url + "/")
        page.wait_for_selector("#robot-error:not([hidden])", timeout=30_000)
        assert "busy" in page.text_content("#robot-error")
        settle(page)
        page.select_option("#jac-rows", index=1)  # a refresh with no chain loaded
        settle(page)
        failing["on"] = False
        page.select_option("#robot", "panda")
        page.wait_for_function("document.querySelector('#status').textContent"
                               ".includes(' links')", timeout=30_000)
        settle(page)
        panda = K.get_robot("panda")
        np.testing.assert_allclose(matrix(page, "#bTe"),
                                   K.transform_wrt_base(panda.chain, panda.q, "e"), atol=TOL)
    finally:
        context.close()
    assert not errors, errors


def test_at_1400_px_every_panel_fits_and_says_what_it_waits_for(browser, server):
    """The newcomer's screen: no panel scrolls sideways (the Jacobian's 7th column was cut),
    the robot menu's text is not cut (its description is a line of its own), slider labels
    read "q1 (°)" (not "q1 1 (°)"), "Rows" stays beside its menu, and until the first answer
    the panels say "loading…" rather than stand blank."""
    context = browser.new_context(viewport={"width": 1400, "height": 1000})
    page = context.new_page()
    held: list = []
    release = {"on": False}

    def chain(route) -> None:
        if release["on"]:
            route.continue_()
        else:
            held.append(route)

    try:
        page.route("**/v1/chain", chain)
        page.goto(server.url + "/")
        loading = page.evaluate("""() => getComputedStyle(document.querySelector('#bTe'),
                                   '::before').content""")
        assert loading == '"loading…"'
        assert page.text_content("#status") == "Loading the robot…"
        for _ in range(500):  # bounded: until the page asked for its chain
            if held:
                break
            page.wait_for_timeout(20)
        release["on"] = True
        for route in held:
            route.continue_()
        page.wait_for_selector("body[data-ready=true]", timeout=30_000)
        settle(page)
        sideways = page.evaluate("""() => [...document.querySelectorAll('*')]
            .filter(e => e.scrollWidth > e.clientWidth + 1
                    && getComputedStyle(e).overflowX !== 'visible').map(e => e.id)""")
        assert sideways == []
        menu = page.evaluate("""() => { const m = document.querySelector('#robot');
            const c = document.createElement('canvas').getContext('2d');
            c.font = getComputedStyle(m).font;
            return [c.measureText(m.selectedOptions[0].text).width, m.clientWidth]; }""")
        assert menu[0] < menu[1] - 20, menu  # the chosen robot's text fits, arrow beside
        assert "prismatic" in page.text_content("#robot-description")
        assert page.text_content("label[for=q-0]") == "q1 (°)"
        top = page.evaluate("""() => [document.querySelector('label[for=jac-rows]'),
            document.querySelector('#jac-rows')].map(e => e.getBoundingClientRect().top)""")
        assert abs(top[0] - top[1]) < 12, top  # on one line
        assert page.evaluate("getComputedStyle(document.querySelector('#bTe'), "
                             "'::before').content") == "none"
    finally:
        context.close()
