"""URDF: reading (any axis, rpy, limits, chain selection), safe parsing, errors, and export."""

from __future__ import annotations

import time

import numpy as np
import pytest

import kinematics as K

from ..conftest import random_chain, random_q

TWO_LINK = """<?xml version="1.0"?>
<robot name="two">
  <link name="base"/><link name="upper"/><link name="fore"/><link name="hand"/>
  <joint name="shoulder" type="revolute">
    <parent link="base"/><child link="upper"/>
    <origin xyz="0 0 0.5" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.5" upper="2.0" velocity="3.0" effort="40"/>
  </joint>
  <joint name="elbow" type="continuous">
    <parent link="upper"/><child link="fore"/>
    <origin xyz="0.4 0 0"/>
    <axis xyz="0 1 0"/>
  </joint>
  <joint name="wrist" type="fixed">
    <parent link="fore"/><child link="hand"/>
    <origin xyz="0.3 0 0" rpy="0 0 1.5707963267948966"/>
  </joint>
</robot>
"""


def test_two_link_arm_with_y_axes(rng):
    """Both joints turn about y: the hand moves in the x-z plane, by hand."""
    chain = K.chain_from_urdf(TWO_LINK)
    assert chain.name == "two" and chain.base_name == "base"
    assert chain.dof == 2
    for t1, t2 in rng.uniform(-np.pi, np.pi, size=(10, 2)):
        kin = K.forward_kinematics(chain, [t1, t2])
        # rotation about +y by t: x -> (cos t, 0, -sin t)
        expected = [0.4 * np.cos(t1) + 0.3 * np.cos(t1 + t2), 0,
                    0.5 - 0.4 * np.sin(t1) - 0.3 * np.sin(t1 + t2)]
        np.testing.assert_allclose(kin.pose("hand")[:3, 3], expected, atol=1e-12)
        np.testing.assert_allclose(kin.pose("hand")[:3, :3],
                                   K.rotation_y(t1 + t2) @ K.rotation_z(np.pi / 2), atol=1e-12)
        np.testing.assert_allclose(kin.jacobian("hand")[:3], [[0, 0], [1, 1], [0, 0]],
                                   atol=1e-12)


def test_limits_are_read():
    chain = K.chain_from_urdf(TWO_LINK)
    moving = [link for link in chain.links if link.joint.is_moving]
    assert moving[0].limits == K.JointLimits(lower=-1.5, upper=2.0, velocity=3.0, effort=40.0)
    assert moving[1].limits is None  # continuous, no <limit>
    assert K.chain_to_dict(chain)["links"][0]["limits"] == {"lower": -1.5, "upper": 2.0,
                                                            "velocity": 3.0, "effort": 40.0}


def test_rpy_is_fixed_axis_roll_pitch_yaw():
    urdf = TWO_LINK.replace('xyz="0 0 0.5" rpy="0 0 0"', 'xyz="0 0 0" rpy="0.1 0.2 0.3"')
    chain = K.chain_from_urdf(urdf, tip="upper")
    R = K.transform_wrt_base(chain, [0.0], "upper")[:3, :3]
    np.testing.assert_allclose(R, K.rotation_z(0.3) @ K.rotation_y(0.2) @ K.rotation_x(0.1),
                               atol=1e-12)


def tree(extra: str = "") -> str:
    return f"""<robot name="tree"><link name="root"/><link name="a"/><link name="b"/>
      <joint name="ja" type="revolute"><parent link="root"/><child link="a"/>
        <axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
      <joint name="jb" type="prismatic"><parent link="root"/><child link="b"/>
        <axis xyz="1 0 0"/><limit lower="0" upper="1" effort="1" velocity="1"/></joint>
      {extra}</robot>"""


def test_tip_selection():
    with pytest.raises(K.URDFError, match=r"several leaves below it \(b, a\); choose the tip|"
                                          r"several leaves below it \(a, b\)"):
        K.chain_from_urdf(tree())
    chain = K.chain_from_urdf(tree(), tip="b")
    assert chain.joint_types == (K.JointType.PRISMATIC, K.JointType.FIXED)
    np.testing.assert_allclose(K.transform_wrt_base(chain, [0.25], "b")[:3, 3], [0.25, 0, 0],
                               atol=1e-12)
    with pytest.raises(K.URDFError, match="unknown tip link 'c'; links are: root, a, b"):
        K.chain_from_urdf(tree(), tip="c")
    with pytest.raises(K.URDFError, match="unknown base link 'x'"):
        K.chain_from_urdf(tree(), base="x", tip="a")
    with pytest.raises(K.URDFError, match="link 'b' is not below link 'a'"):
        K.chain_from_urdf(tree(), base="a", tip="b")


@pytest.mark.parametrize(("urdf", "error", "message"), [
    ("<robot><link name='a'/>", K.URDFError, "malformed XML"),
    ("<robt/>", K.URDFError, "root element must be <robot>"),
    ("<robot/>", K.URDFError, "has no <link>"),
    (tree('<joint name="jc" type="ball"><parent link="a"/><child link="b"/></joint>'),
     K.URDFError, "joint 'jc': unknown joint type 'ball'"),
    (tree('<joint name="jf" type="floating"><parent link="a"/><child link="b"/></joint>'),
     K.UnsupportedJointError, "joint 'jf': floating joints"),
    (tree('<joint name="jp" type="planar"><parent link="a"/><child link="b"/></joint>'),
     K.UnsupportedJointError, "planar joints"),
    (tree('<link name="c"/><joint name="jm" type="revolute"><parent link="a"/><child link="c"/>'
          '<mimic joint="ja"/></joint>'), K.UnsupportedJointError, "mimic joints are not"),
    (tree('<joint name="jx" type="fixed"><parent link="a"/><child link="ghost"/></joint>'),
     K.URDFError, "joint 'jx': child link 'ghost' is not defined"),
    (tree('<joint name="jx" type="fixed"><parent link="a"/><child link="b"/></joint>'),
     K.URDFError, "link 'b' is the child of joints 'jb' and 'jx'"),
    (tree('<joint name="jx" type="fixed"><parent link="a"/><child link="root"/></joint>'),
     K.URDFError, "the joints form a cycle through links root, a, b"),
    (tree('<joint name="jx" type="fixed"><parent link="a"/></joint>'),
     K.URDFError, "joint 'jx': needs <parent link=...> and <child link=...>"),
    (TWO_LINK.replace('xyz="0.4 0 0"', 'xyz="0.4 0"'), K.URDFError,
     "joint 'elbow': xyz='0.4 0' must be three finite numbers"),
    (TWO_LINK.replace('<axis xyz="0 1 0"/>\n    <limit', '<axis xyz="0 0 0"/>\n    <limit'),
     K.URDFError, "joint 'shoulder': the axis must not be zero"),
    # numbers are ASCII decimals: float() read '1_0' as 10 and '١' or '１' as 1
    (TWO_LINK.replace('xyz="0.4 0 0"', 'xyz="0.4 1_0 0"'), K.URDFError,
     "line 12: joint 'elbow': xyz='0.4 1_0 0' is not a list of decimal numbers"),
    (TWO_LINK.replace('rpy="0 0 1.57', 'rpy="\u0661 0 1.57'), K.URDFError,
     "joint 'wrist': rpy='\u0661 0 1.5707963267948966' is not a list of decimal numbers"),
    (TWO_LINK.replace('upper="2.0"', 'upper="\uff12"'), K.URDFError,
     "joint 'shoulder': upper='\uff12' must be a finite number"),
    (TWO_LINK.replace('effort="40"', 'effort="4_0"'), K.URDFError,
     "joint 'shoulder': effort='4_0' must be a finite number"),
    (TWO_LINK.replace('velocity="3.0"', 'velocity="3.0 1"'), K.URDFError,
     "joint 'shoulder': velocity='3.0 1' must be a finite number"),
    ("<robot>" + "<gazebo>" * 1_000 + "</gazebo>" * 1_000 + "</robot>", K.URDFError,
     "line 1: URDF nests elements more than 1000 deep"),
])
def test_bad_urdf(urdf, error, message):
    with pytest.raises(error, match=message):
        K.chain_from_urdf(urdf)


BILLION_LAUGHS = """<?xml version="1.0"?>
<!DOCTYPE lolz [
 <!ENTITY lol "lol">
 <!ENTITY lol2 "&lol;&lol;&lol;&lol;&lol;&lol;&lol;&lol;&lol;&lol;">
 <!ENTITY lol3 "&lol2;&lol2;&lol2;&lol2;&lol2;&lol2;&lol2;&lol2;&lol2;&lol2;">
 <!ENTITY lol4 "&lol3;&lol3;&lol3;&lol3;&lol3;&lol3;&lol3;&lol3;&lol3;&lol3;">
 <!ENTITY lol5 "&lol4;&lol4;&lol4;&lol4;&lol4;&lol4;&lol4;&lol4;&lol4;&lol4;">
 <!ENTITY lol6 "&lol5;&lol5;&lol5;&lol5;&lol5;&lol5;&lol5;&lol5;&lol5;&lol5;">
 <!ENTITY lol7 "&lol6;&lol6;&lol6;&lol6;&lol6;&lol6;&lol6;&lol6;&lol6;&lol6;">
 <!ENTITY lol8 "&lol7;&lol7;&lol7;&lol7;&lol7;&lol7;&lol7;&lol7;&lol7;&lol7;">
 <!ENTITY lol9 "&lol8;&lol8;&lol8;&lol8;&lol8;&lol8;&lol8;&lol8;&lol8;&lol8;">
]>
<robot name="&lol9;"><link name="a"/></robot>
"""


def test_xml_bomb_is_refused_without_expansion():
    start = time.perf_counter()
    with pytest.raises(K.URDFError, match="must not contain a DTD"):
        K.chain_from_urdf(BILLION_LAUGHS)
    assert time.perf_counter() - start < 1.0


def test_external_entity_is_refused():
    xxe = ('<?xml version="1.0"?><!DOCTYPE r [<!ENTITY x SYSTEM "file:///etc/passwd">]>'
           '<robot name="&x;"><link name="a"/></robot>')
    with pytest.raises(K.URDFError, match="must not contain a DTD"):
        K.chain_from_urdf(xxe)


def test_numbers_in_xml_white_space_are_read():
    """Tabs, new lines and several spaces between numbers, and around one, as XML has them."""
    urdf = TWO_LINK.replace('xyz="0.4 0 0"', 'xyz="\t0.4\n  0   0 "').replace(
        'lower="-1.5"', 'lower=" -1.5e0 "')
    chain = K.chain_from_urdf(urdf)
    np.testing.assert_allclose(chain.zero_transforms[2][:3, 3], [0.4, 0, 0])  # by hand
    assert chain.limits_by_joint()["shoulder_axis"]["lower"] == -1.5


def test_size_is_bounded():
    with pytest.raises(K.URDFError, match="the limit is 1000"):
        K.chain_from_urdf(TWO_LINK + " " * 1000, max_bytes=1000)


def test_round_trip_through_urdf(rng):
    for _ in range(30):
        chain = random_chain(rng)
        back = K.chain_from_urdf(K.chain_to_urdf(chain))
        assert back.frame_names == chain.frame_names
        assert back.joint_types == chain.joint_types
        q = random_q(rng, chain)
        np.testing.assert_allclose(K.base_transforms(back, q), K.base_transforms(chain, q),
                                   atol=1e-12)


def test_round_trip_keeps_limits():
    chain = K.chain_from_urdf(TWO_LINK)
    back = K.chain_from_urdf(K.chain_to_urdf(chain))
    assert [link.limits for link in back.links] == [link.limits for link in chain.links]


def test_round_trip_through_course_json(rng):
    chain = K.chain_from_urdf(TWO_LINK)
    back = K.chain_from_dict(K.chain_to_dict(chain))
    assert back.frame_names == chain.frame_names
    assert [link.limits for link in back.links] == [link.limits for link in chain.links]
    q = rng.uniform(-1, 1, size=2)
    np.testing.assert_array_equal(K.base_transforms(back, q), K.base_transforms(chain, q))
