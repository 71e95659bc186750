"""MJCF in and out, against MuJoCo itself (the ``mujoco`` package, a test oracle only): random
serial models with every orientation form, hinge and slide joints on arbitrary axes with
their own ``pos``, ranges, default classes and fixed bodies between; the built-ins exported
and loaded back by MuJoCo; a base pose; and the documents that are refused."""

from __future__ import annotations

import math

import numpy as np
import pytest

import kinematics as K

mujoco = pytest.importorskip("mujoco")

INERTIAL = '<inertial pos="0 0 0" mass="1" diaginertia="0.1 0.1 0.1"/>'


def random_orientation(rng: np.random.Generator, degrees: bool) -> str:
    form = rng.choice(["none", "quat", "euler", "axisangle", "xyaxes", "zaxis"])
    unit = (lambda a: a * 180 / math.pi) if degrees else (lambda a: a)
    numbers = lambda values: " ".join(f"{v:.17g}" for v in values)  # noqa: E731
    if form == "quat":
        return f'quat="{numbers(rng.normal(size=4))}"'  # MuJoCo normalises it, as we do
    if form == "euler":
        return f'euler="{numbers(unit(rng.uniform(-3, 3, 3)))}"'
    if form == "axisangle":
        return f'axisangle="{numbers([*rng.normal(size=3), unit(rng.uniform(-3, 3))])}"'
    if form == "xyaxes":
        return f'xyaxes="{numbers(rng.normal(size=6))}"'
    if form == "zaxis":
        return f'zaxis="{numbers(rng.normal(size=3))}"'
    return ""


def random_model(seed: int) -> tuple[str, list[str]]:
    """A serial model of 2-7 bodies, and the names of its bodies root first."""
    rng = np.random.default_rng(seed)
    degrees = bool(rng.integers(2))
    eulerseq = "".join(rng.permutation(list("xyz"))) if rng.integers(2) else \
        "".join(rng.permutation(list("XYZ")))
    count = int(rng.integers(2, 8))
    names, opened = [], []
    for k in range(count):
        name = f"body{k}"
        names.append(name)
        pos = " ".join(f"{v:.17g}" for v in rng.uniform(-0.4, 0.4, 3))
        body = f'<body name="{name}" pos="{pos}" {random_orientation(rng, degrees)}>{INERTIAL}'
        if k == 0 or rng.uniform() < 0.85:  # else a fixed body between
            kind = "hinge" if rng.uniform() < 0.7 else "slide"
            axis = " ".join(f"{v:.17g}" for v in rng.normal(size=3))
            jpos = " ".join(f"{v:.17g}" for v in rng.uniform(-0.1, 0.1, 3))
            low, high = sorted(rng.uniform(-1.5, 1.5, 2))
            if kind == "hinge" and degrees:
                low, high = math.degrees(low), math.degrees(high)
            limited = rng.choice(["", 'limited="true"', 'limited="false"'])
            classed = 'class="tilted"' if rng.uniform() < 0.2 else ""
            axis_attr = "" if classed else f'axis="{axis}"'
            body += (f'<joint name="j{k}" type="{kind}" {axis_attr} pos="{jpos}" {classed} '
                     f'range="{low:.17g} {high:.17g}" {limited}/>')
        opened.append(body)
    xml = (f'<mujoco model="random{seed}"><compiler angle="{"degree" if degrees else "radian"}" '
           f'eulerseq="{eulerseq}"/><default><default class="tilted"><joint axis="0.3 -0.5 0.8"/>'
           f'</default></default><worldbody>{"".join(opened)}{"</body>" * count}'
           '</worldbody></mujoco>')
    return xml, names


def mujoco_state(xml: str, q: np.ndarray):
    model = mujoco.MjModel.from_xml_string(xml)
    data = mujoco.MjData(model)
    data.qpos[:] = q
    mujoco.mj_kinematics(model, data)
    mujoco.mj_comPos(model, data)
    return model, data


@pytest.mark.parametrize("seed", range(40))
def test_tip_pose_and_jacobian_equal_mujocos(seed):
    xml, names = random_model(seed)
    chain = K.chain_from_mjcf(xml)
    tip = names[-1]
    assert chain.frame_names[0] == "world" and chain.frame_names[-1] == tip
    rng = np.random.default_rng(100 + seed)
    for _ in range(3):
        q = rng.uniform(-1.0, 1.0, chain.dof)
        model, data = mujoco_state(xml, q)
        assert model.nq == chain.dof
        body = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, tip)
        T = K.transform_wrt_base(chain, q, tip)
        np.testing.assert_allclose(T[:3, 3], data.xpos[body], atol=1e-9)
        np.testing.assert_allclose(T[:3, :3], data.xmat[body].reshape(3, 3), atol=1e-9)
        jacp, jacr = np.zeros((3, model.nv)), np.zeros((3, model.nv))
        mujoco.mj_jac(model, data, jacp, jacr, data.xpos[body], body)
        np.testing.assert_allclose(K.jacobian(chain, q, tip), np.vstack([jacr, jacp]),
                                   atol=1e-9)
        for name in names:  # every body's frame, not only the tip's
            k = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, name)
            np.testing.assert_allclose(K.transform_wrt_base(chain, q, name)[:3, 3],
                                       data.xpos[k], atol=1e-9)


@pytest.mark.parametrize("seed", range(40))
def test_limits_are_mujocos(seed):
    xml, _ = random_model(seed)
    chain = K.chain_from_mjcf(xml)
    model = mujoco.MjModel.from_xml_string(xml)
    moving = [chain.links[j - 1] for j in chain.moving_links]
    for joint, link in enumerate(moving):
        if model.jnt_limited[joint]:
            assert link.limits is not None
            np.testing.assert_allclose([link.limits.lower, link.limits.upper],
                                       model.jnt_range[joint], atol=1e-12)
        else:
            assert link.limits is None


@pytest.mark.parametrize("robot", list(K.ROBOTS))
def test_the_built_ins_exported_load_in_mujoco_with_the_same_poses_and_limits(robot):
    chain = K.get_robot(robot).chain
    xml = K.chain_to_mjcf(chain)
    q = np.random.default_rng(5).uniform(-1.0, 1.0, chain.dof)
    model, data = mujoco_state(xml, q)
    assert model.nq == chain.dof
    for k, name in enumerate(chain.frame_names[1:], start=1):
        body = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, name)
        T = K.transform_wrt_base(chain, q, k)
        np.testing.assert_allclose(data.xpos[body], T[:3, 3], atol=1e-9)
        np.testing.assert_allclose(data.xmat[body].reshape(3, 3), T[:3, :3], atol=1e-9)
    for joint, j in enumerate(chain.moving_links):
        limits = chain.links[j - 1].limits
        if limits is not None and limits.lower is not None:
            assert model.jnt_limited[joint]
            np.testing.assert_allclose(model.jnt_range[joint], [limits.lower, limits.upper])
    again = K.chain_from_mjcf(xml)  # and read back by us
    np.testing.assert_allclose(K.transform_wrt_base(again, q, "e"),
                               K.transform_wrt_base(chain, q, "e"), atol=1e-12)


def test_a_base_pose_moves_every_base_frame_answer_by_exactly_that_transform():
    chain, q = K.assignment_arm().chain, K.assignment_arm().q
    T = K.transform_from(K.rotation_from_ypr(0.4, -0.3, 1.1), [0.5, -1.2, 0.8])
    placed = chain.with_base(T)
    for k in range(1, chain.n_links + 1):  # frame 0 is now the world
        np.testing.assert_allclose(K.transform_wrt_base(placed, q, k),
                                   T @ K.transform_wrt_base(chain, q, k), atol=1e-12)
    R = np.kron(np.eye(2), T[:3, :3])  # both rows of the twist turn with the base
    np.testing.assert_allclose(K.jacobian(placed, q), R @ K.jacobian(chain, q), atol=1e-12)
    np.testing.assert_allclose(K.transform(placed, q, "3", wrt="5"),
                               K.transform(chain, q, "3", wrt="5"), atol=1e-12)


MINIMAL = ('<mujoco><worldbody><body name="a"><joint type="hinge"/>' + INERTIAL
           + '</body></worldbody></mujoco>')


@pytest.mark.parametrize(("xml", "words"), [
    ('<mujoco><include file="arm.xml"/><worldbody/></mujoco>', "<include> is not read"),
    ('<!DOCTYPE mujoco [<!ENTITY x "y">]><mujoco/>', "must not contain a DTD"),
    ('<mujoco><worldbody><body name="a"><joint type="ball"/></body></worldbody></mujoco>',
     "ball joints"),
    ('<mujoco><worldbody><body name="a"><freejoint/></body></worldbody></mujoco>',
     "free joint"),
    ('<mujoco><worldbody><body name="a"><joint/><joint/></body></worldbody></mujoco>',
     "2 joints in one body"),
    ('<mujoco><worldbody><body name="a"/><body name="b"/></worldbody></mujoco>',
     "several leaves below it (a, b)"),
    ('<robot/>', "the root element must be <mujoco>"),
    ('<mujoco><worldbody><frame><body name="a"/></frame></worldbody></mujoco>',
     "<frame> is not read"),
    ('<mujoco><worldbody><body name="a"><joint ref="0.3"/></body></worldbody></mujoco>',
     "reference position is not 0"),
    # numbers are ASCII decimals: float() took '1_0' as 10 and '١' or '１' as 1 (or raised a
    # ValueError, a 500, for ref="abc")
    ('<mujoco><worldbody><body name="a"><joint ref="abc"/></body></worldbody></mujoco>',
     "line 1: joint 'a_joint': ref='abc' must be one finite number, in ASCII decimals"),
    ('<mujoco><worldbody><body name="a" pos="1_0 0 0"><joint/></body></worldbody></mujoco>',
     "body 'a': pos='1_0 0 0' must be 3 finite numbers, in ASCII decimals"),
    ('<mujoco><worldbody><body name="a"><joint axis="0 0 \u0661"/></body></worldbody>'
     '</mujoco>', "joint 'a_joint': axis='0 0 \u0661' must be 3 finite numbers"),
    ('<mujoco><worldbody><body name="a"><joint range="0 \uff11"/></body></worldbody></mujoco>',
     "joint 'a_joint': range='0 \uff11' must be 2 finite numbers"),
    ('<mujoco><worldbody><body name="a" pos="0\u00a00 0"><joint/></body></worldbody></mujoco>',
     r"pos='0\\xa00 0' must be 3 finite numbers"),  # XML's white space has no no-break space
    ('<mujoco><default><default class="c1"><joint axis="1 0 x"/></default></default>'
     '<worldbody><body name="a"><joint class="c1"/></body></worldbody></mujoco>',
     "line 1: joint 'a_joint': axis='1 0 x' must be 3 finite numbers"),
])
def test_refused_documents_say_why(xml, words):
    with pytest.raises(K.ChainError, match=words.replace("(", r"\(").replace(")", r"\)")) as e:
        K.chain_from_mjcf(xml)
    assert e.value.location == ("mjcf",)


def nested(tag: str, depth: int, inner: str = "") -> str:
    """``depth`` ``<tag>`` elements, one in another (a class or a name each), around ``inner``."""
    attribute = "class" if tag == "default" else "name"
    return ("".join(f'<{tag} {attribute}="c{k}">' for k in range(depth)) + inner
            + f"</{tag}>" * depth)


@pytest.mark.parametrize(("depth", "refused"), [(997, False), (998, True), (1_500, True)])
def test_nesting_is_bounded_and_read_without_recursion(depth, refused):
    """1,500 nested ``<default>`` was a RecursionError (a 500): the document is refused past
    ``max_depth`` (1,000 by default; mujoco, default, 997 classes and a joint are 1,000),
    and within it any nesting of classes is read, the innermost's joint attributes kept."""
    xml = ("<mujoco><default>" + nested("default", depth, '<joint range="-10 20"/>')
           + "</default><worldbody><body name=\"a\">"
           + f'<joint class="c{depth - 1}"/>{INERTIAL}</body></worldbody></mujoco>')
    if refused:
        with pytest.raises(K.MJCFError, match="nests elements more than 1000 deep") as e:
            K.chain_from_mjcf(xml)
        assert e.value.location == ("mjcf",) and e.value.line == 1
    else:
        chain = K.chain_from_mjcf(xml)
        assert chain.limits_by_joint()["a"] == {"lower": math.radians(-10),
                                               "upper": math.radians(20)}


def test_nested_bodies_are_bounded_by_max_depth_and_walked_without_recursion():
    """mujoco > worldbody > 1,200 bodies > joint, 1,203 deep: the bodies' walk and the path
    are loops (1,200 frames deep would be a RecursionError); ``max_depth`` bounds it."""
    bodies = nested("body", 1_200, '<joint type="slide"/>')
    xml = f"<mujoco><worldbody>{bodies}</worldbody></mujoco>"
    chain = K.chain_from_mjcf(xml, max_depth=1_203, max_elements=10_000)
    assert chain.n_links == 1_200 and chain.dof == 1
    with pytest.raises(K.MJCFError, match="more than 1202 deep"):
        K.chain_from_mjcf(xml, max_depth=1_202, max_elements=10_000)


def test_size_bound_and_a_chain_by_base_and_tip():
    with pytest.raises(K.MJCFError, match="bytes; the limit is 100"):
        K.chain_from_mjcf(MINIMAL, max_bytes=100)
    xml, names = random_model(3)
    chain = K.chain_from_mjcf(xml, base=names[0], tip=names[-1])
    assert chain.frame_names[0] == names[0]
    with pytest.raises(K.MJCFError, match="unknown tip body 'nope'; bodies are: world"):
        K.chain_from_mjcf(xml, tip="nope")
