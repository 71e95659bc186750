"""Every library error belongs to one tree and says where it is, as data; URDF and YPR
details found by reading the code."""

from __future__ import annotations

import inspect

import numpy as np
import pytest

import kinematics as K
from kinematics import exceptions

from ..conftest import random_rotation

LINK = np.eye(4).tolist()


def test_every_exception_the_package_exports_is_in_the_tree():
    classes = [value for value in vars(K).values()
               if inspect.isclass(value) and issubclass(value, Exception)]
    assert len(classes) >= 20
    for cls in classes:
        assert issubclass(cls, K.KinematicsError), cls
        assert cls.__module__ == "kinematics.exceptions", cls
        assert cls.__name__ in exceptions.__doc__, f"{cls.__name__} missing from the tree"


def test_codes_are_chosen_names():
    codes = {cls.code for cls in vars(exceptions).values()
             if inspect.isclass(cls) and issubclass(cls, K.KinematicsError)}
    assert "urdf" in codes and "dh_format" in codes and "improper_rotation" in codes
    assert all(code == code.lower() and " " not in code for code in codes)


def test_locations_of_course_form_errors():
    bad = np.eye(4)
    bad[0, 1] = 0.5
    with pytest.raises(K.ImproperRotationError) as info:
        K.Chain.from_transforms([LINK, LINK, bad], [0, 0, 0])
    assert info.value.location == ("links", 2, "transform")
    with pytest.raises(K.JointTypeError) as info:
        K.Chain.from_transforms([LINK, LINK], [0, "hinge"])
    assert info.value.location == ("links", 1, "joint")
    with pytest.raises(K.FrameNameError) as info:
        K.Chain.from_transforms([LINK, LINK], [0, 0], names=["a", "a"])
    assert info.value.location == ("links", 1, "name")


def test_locations_of_dh_errors():
    rows = [{"a": 0.1, "alpha": 0, "d": 0, "theta": 0}] * 3
    with pytest.raises(K.DHFormatError) as info:
        K.chain_from_dh([*rows[:2], {"a": "x", "alpha": 0, "d": 0, "theta": 0}])
    assert info.value.location == ("dh", "rows", 2, "a")
    with pytest.raises(K.DHFormatError) as info:
        K.chain_from_dh([rows[0], {"a": 0, "alpha": 0, "theta": 0}])
    assert info.value.location == ("dh", "rows", 1, "d")
    with pytest.raises(K.JointTypeError) as info:
        K.chain_from_dh([{**rows[0], "joint": "fixed"}])
    assert info.value.location == ("dh", "rows", 0, "joint")
    tool = np.eye(4)
    tool[3, 0] = 1.0
    with pytest.raises(K.BottomRowError) as info:
        K.chain_from_dh(rows, tool=tool)
    assert info.value.location == ("tool",)


def test_urdf_errors_say_the_line():
    urdf = '<robot name="r">\n<link name="a"/>\n<link name="b"/>\n<joint name="j" type="hinge">' \
           '<parent link="a"/><child link="b"/></joint>\n</robot>'
    with pytest.raises(K.URDFError) as info:
        K.chain_from_urdf(urdf)
    assert info.value.location == ("urdf",) and info.value.line == 4
    assert str(info.value).startswith("line 4: joint 'j': unknown joint type 'hinge'")
    with pytest.raises(K.URDFError) as info:
        K.chain_from_urdf("<robot>\n<link name='a'>\n</robot>")
    assert info.value.line == 3 and "malformed XML" in str(info.value)


def test_urdf_duplicate_link_names_are_named():
    urdf = ('<robot name="r"><link name="a"/>\n<link name="a"/><joint name="j" type="fixed">'
            '<parent link="a"/><child link="a"/></joint></robot>')
    with pytest.raises(K.URDFError, match=r"line 2: link name 'a' is defined twice \(first on "
                       r"line 1\)"):
        K.chain_from_urdf(urdf)


@pytest.mark.parametrize("value", ["nan", "inf", "-inf", "x"])
def test_urdf_limits_must_be_finite(value):
    urdf = ('<robot name="r"><link name="a"/><link name="b"/><joint name="j" type="revolute">'
            f'<parent link="a"/><child link="b"/><axis xyz="0 0 1"/><limit lower="{value}" '
            'upper="1" effort="1" velocity="1"/></joint></robot>')
    with pytest.raises(K.URDFError, match=r"lower=.* must be a finite number"):
        K.chain_from_urdf(urdf)


def test_urdf_text_with_an_encoding_declaration():
    """Text is already decoded: a declared encoding must not make expat decode it again."""
    urdf = ('<?xml version="1.0" encoding="ISO-8859-1"?><robot name="bras articulé">'
            '<link name="base"/><link name="épaule"/><joint name="j" type="continuous">'
            '<parent link="base"/><child link="épaule"/><axis xyz="0 0 1"/></joint></robot>')
    chain = K.chain_from_urdf(urdf)
    assert chain.name == "bras articulé" and chain.frame_names == ("base", "épaule")
    assert K.chain_from_urdf(urdf.encode("latin-1")).frame_names == ("base", "épaule")


def test_urdf_is_bounded_before_the_chain_is_built():
    joints = "".join(f'<link name="l{i + 1}"/><joint name="j{i}" type="fixed"><parent '
                     f'link="l{i}"/><child link="l{i + 1}"/></joint>' for i in range(300))
    urdf = f'<robot name="r"><link name="l0"/>{joints}</robot>'
    with pytest.raises(K.URDFError, match="has 300 joints; the limit is 256 links"):
        K.chain_from_urdf(urdf, max_links=256)
    with pytest.raises(K.URDFError, match="more than 100 elements"):
        K.chain_from_urdf(urdf, max_elements=100)


def test_chain_from_dict_with_an_unknown_limits_key():
    data = {"links": [{"transform": LINK, "limits": {"lower": -1, "maximum": 2}}]}
    with pytest.raises(K.JointLimitsError) as info:
        K.chain_from_dict(data)
    assert info.value.location == ("links", 0, "limits")


@pytest.mark.parametrize("limits", [K.JointLimits(lower=float("nan")),
                                    K.JointLimits(lower=1.0, upper=-1.0),
                                    K.JointLimits(velocity=float("inf"))])
def test_bad_limits_are_refused(limits):
    with pytest.raises(K.JointLimitsError):
        K.Chain(links=(K.Link(np.eye(4), "revolute", limits=limits),))


def test_limits_belong_to_joints_only():
    with pytest.raises(K.JointLimitsError, match="a fixed joint has no limits"):
        K.Chain(links=(K.Link(np.eye(4), "fixed", limits=K.JointLimits(lower=0.0)),))


def test_unknown_names_are_echoed_truncated():
    chain = K.assignment_arm().chain
    with pytest.raises(K.UnknownFrameError) as info:
        chain.frame_index("x" * 10_000)
    assert len(str(info.value)) < 200 and "…" in str(info.value)
    with pytest.raises(K.UnknownRobotError) as info:
        K.get_robot("r" * 10_000)
    assert len(str(info.value)) < 200


def test_ypr_round_trip_near_and_at_gimbal_lock(rng):
    """R -> (yaw, pitch, roll) -> R holds to 1e-12 everywhere, pitch ±π/2 included."""
    rotations = [random_rotation(rng) for _ in range(200)]
    for pitch in (np.pi / 2, -np.pi / 2):
        for offset in (0.0, 1e-9, -1e-9, 1e-7, 1e-12):
            for yaw, roll in rng.uniform(-np.pi, np.pi, size=(5, 2)):
                rotations.append(K.rotation_from_ypr(yaw, pitch + offset, roll))
    for R in rotations:
        np.testing.assert_allclose(K.rotation_from_ypr(*K.ypr_from_rotation(R)), R,
                                   atol=1e-12, rtol=0)


def test_urdf_export_round_trip_at_gimbal_lock():
    T = K.transform_from(K.rotation_from_ypr(0.3, np.pi / 2 - 1e-9, -0.2), [0.1, 0.2, 0.3])
    chain = K.Chain.from_transforms([T, T], ["revolute", "fixed"])
    again = K.chain_from_urdf(K.chain_to_urdf(chain))
    np.testing.assert_allclose(again.zero_transforms, chain.zero_transforms, atol=1e-12, rtol=0)
