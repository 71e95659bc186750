"""Hand-written submissions: the course template's two classes with their methods filled in,
correctly in several ways (loops, vectorised, recursive products, ``\\`` and ``/`` for the
inverse) and with each mistake the grader names. A submission is the template with the
method bodies given here, so each one differs from the others only where it says.
"""

from __future__ import annotations

import textwrap

from kinematics.grading import Submission, submission_from_files

GM_CONSTRUCTOR = """
function self = geometricModel(iTj_0, jointType)
    if nargin > 1
        self.iTj_0 = iTj_0;
        self.iTj = iTj_0;
        self.jointType = jointType;
        self.jointNumber = length(jointType);
        self.q = zeros(self.jointNumber, 1);
    else
        error('Not enough input arguments (iTj_0) (jointType)')
    end
end
"""
KM_CONSTRUCTOR = """
function self = kinematicModel(gm)
    if nargin > 0
        self.gm = gm;
        self.J = zeros(6, self.gm.jointNumber);
    else
        error('Not enough input arguments (geometricModel)')
    end
end
"""


def _indent(text: str, spaces: int) -> str:
    return textwrap.indent(textwrap.dedent(text).strip("\n"), " " * spaces)


def geometric_model(update: str, base: str, *, constructor: str = GM_CONSTRUCTOR,
                    update_signature: str = "updateDirectGeometry(self, q)",
                    private: str = "", local: str = "") -> str:
    """geometricModel.m: the template with these bodies (and private methods, local
    functions)."""
    private_block = "" if not private else (
        "    methods (Access = private)\n" + _indent(private, 8) + "\n    end\n")
    return (
        "classdef geometricModel < handle\n    properties\n        iTj_0\n        iTj\n"
        "        jointType\n        jointNumber\n        q\n    end\n    methods\n"
        f"{_indent(constructor, 8)}\n"
        f"        function {update_signature}\n{_indent(update, 12)}\n        end\n"
        f"        function [bTk] = getTransformWrtBase(self, k)\n{_indent(base, 12)}\n"
        f"        end\n    end\n{private_block}end\n{textwrap.dedent(local)}")


def kinematic_model(jacobian: str, *, private: str = "") -> str:
    """kinematicModel.m: the template with this updateJacobian body."""
    private_block = "" if not private else (
        "    methods (Access = private)\n" + _indent(private, 8) + "\n    end\n")
    return (
        "classdef kinematicModel < handle\n    properties\n        gm\n        J\n    end\n"
        f"    methods\n{_indent(KM_CONSTRUCTOR, 8)}\n"
        f"        function updateJacobian(self)\n{_indent(jacobian, 12)}\n        end\n"
        f"    end\n{private_block}end\n")


# ---- updateDirectGeometry -----------------------------------------------------------------

UPDATE_SWITCH = """
self.q = q;
for i = 1:self.jointNumber
    switch self.jointType(i)
        case 0
            T = [cos(q(i)) -sin(q(i)) 0 0;
                 sin(q(i))  cos(q(i)) 0 0;
                 0 0 1 0;
                 0 0 0 1];
        case 1
            T = [1 0 0 0; 0 1 0 0; 0 0 1 q(i); 0 0 0 1];
    end
    self.iTj(:,:,i) = self.iTj_0(:,:,i) * T;
end
"""
UPDATE_VECTORISED = """
n = self.jointNumber;
q = q(:)';
rev = self.jointType(:)' == 0;
theta = q .* rev;
M = repmat(eye(4), [1 1 n]);
M(1, 1, :) = cos(theta);
M(1, 2, :) = -sin(theta);
M(2, 1, :) = sin(theta);
M(2, 2, :) = cos(theta);
M(3, 4, :) = q .* ~rev;
for i = 1:n
    self.iTj(:, :, i) = self.iTj_0(:, :, i) * M(:, :, i);
end
self.q = q';
"""
UPDATE_HELPERS = """
self.q = q;
for i = 1:self.jointNumber
    self.iTj(:,:,i) = self.iTj_0(:,:,i) * self.jointMotion(i, q(i));
end
"""
JOINT_MOTION = """
function M = jointMotion(self, i, value)
    if self.jointType(i) == 0
        M = [rotz_rad(value) zeros(3, 1); 0 0 0 1];
    else
        M = [eye(3) [0; 0; value]; 0 0 0 1];
    end
end
"""
ROTZ_RAD = """
function R = rotz_rad(t)
    R = [cos(t) -sin(t) 0; sin(t) cos(t) 0; 0 0 1];
end
"""


def update_with(revolute: str, prismatic: str = "A = eye(4); A(3, 4) = q(i);",
                product: str = "self.iTj_0(:,:,i) * A", joints: str = "self.jointNumber",
                test: str = "self.jointType(i) == 0") -> str:
    """A loop over the joints: ``A`` the joint's motion from these statements."""
    return (f"for i = 1:{joints}\n    if {test}\n        {revolute}\n    else\n"
            f"        {prismatic}\n    end\n    self.iTj(:,:,i) = {product};\nend\n"
            "self.q = q;")


RZ = "A = [cos(q(i)) -sin(q(i)) 0 0; sin(q(i)) cos(q(i)) 0 0; 0 0 1 0; 0 0 0 1];"

# ---- getTransformWrtBase --------------------------------------------------------------------

BASE_WHILE = """
bTk = eye(4);
i = 1;
while i <= k
    bTk = bTk * self.iTj(:,:,i);
    i = i + 1;
end
"""
BASE_RECURSIVE = """
if k == 0
    bTk = eye(4);
else
    bTk = self.getTransformWrtBase(k - 1) * self.iTj(:,:,k);
end
"""
BASE_DIVIDED = """
% bTn / kTn: the whole chain, then the links after k taken off with '/'
bTn = eye(4);
for i = 1:self.jointNumber
    bTn = bTn * self.iTj(:,:,i);
end
kTn = eye(4);
for i = k+1:self.jointNumber
    kTn = kTn * self.iTj(:,:,i);
end
bTk = bTn / kTn;
"""


def base_with(step: str = "bTk = bTk * self.iTj(:,:,i);", last: str = "k",
              after: str = "") -> str:
    """A product loop over links 1..last, then ``after``."""
    return f"bTk = eye(4);\nfor i = 1:{last}\n    {step}\nend\n{after}"


# ---- updateJacobian -------------------------------------------------------------------------

JACOBIAN_SKEW = """
n = self.gm.jointNumber;
bTn = self.gm.getTransformWrtBase(n);
for i = 1:n
    bTi = self.gm.getTransformWrtBase(i);
    k = bTi(1:3, 3);
    r = bTn(1:3, 4) - bTi(1:3, 4);
    S = [0 -k(3) k(2); k(3) 0 -k(1); -k(2) k(1) 0];
    if self.gm.jointType(i) == 0
        self.J(1:3, i) = k;
        self.J(4:6, i) = S * r;
    else
        self.J(1:3, i) = [0; 0; 0];
        self.J(4:6, i) = k;
    end
end
"""
JACOBIAN_VECTORISED = """
n = self.gm.jointNumber;
T = zeros(4, 4, n);
for i = 1:n
    T(:, :, i) = self.gm.getTransformWrtBase(i);
end
Z = reshape(T(1:3, 3, :), 3, n);
P = reshape(T(1:3, 4, :), 3, n);
rev = self.gm.jointType(:)' == 0;
self.J = [Z .* rev; cross(Z, P(:, n) - P) .* rev + Z .* ~rev];
"""
JACOBIAN_RECURSIVE = "self.J = self.columns(self.gm.jointNumber, self.gm.jointNumber);"
COLUMNS = """
function Jk = columns(self, j, n)
    % columns 1..j of the Jacobian of frame n, the last one built first
    if j == 0
        Jk = zeros(6, 0);
        return
    end
    bTj = self.gm.getTransformWrtBase(j);
    bTn = self.gm.getTransformWrtBase(n);
    z = bTj(1:3, 3);
    if self.gm.jointType(j) == 0
        c = [z; cross(z, bTn(1:3, 4) - bTj(1:3, 4))];
    else
        c = [0; 0; 0; z];
    end
    Jk = [self.columns(j - 1, n), c];
end
"""
JACOBIAN_BACKSLASH = """
n = self.gm.jointNumber;
bTe = self.gm.getTransformWrtBase(n);
for j = 1:n
    bTj = self.gm.getTransformWrtBase(j);
    jTe = bTj \\ bTe;
    R = bTj(1:3, 1:3);
    if self.gm.jointType(j) == 0
        self.J(:, j) = [R(:, 3); R * cross([0; 0; 1], jTe(1:3, 4))];
    else
        self.J(:, j) = [zeros(3, 1); R(:, 3)];
    end
end
"""


def jacobian_with(column: str = "self.J(:, j) = [z; cross(z, pe - p)];",
                  prismatic: str = "self.J(:, j) = [0; 0; 0; z];", end_frame: str = "n",
                  after: str = "", joints: str = "n") -> str:
    """A loop over the columns; z, p the joint's axis and origin, pe the end's origin."""
    return (f"n = self.gm.jointNumber;\nbTe = self.gm.getTransformWrtBase({end_frame});\n"
            f"pe = bTe(1:3, 4);\nfor j = 1:{joints}\n    bTj = self.gm.getTransformWrtBase(j);\n"
            "    z = bTj(1:3, 3);\n    p = bTj(1:3, 4);\n"
            f"    if self.gm.jointType(j) == 0\n        {column}\n    else\n"
            f"        {prismatic}\n    end\nend\n{after}")


# ---- the submissions ------------------------------------------------------------------------

Files = dict[str, str]


def submission(name: str, files: Files) -> Submission:
    """The files as a submission (their text as UTF-8)."""
    return submission_from_files(name, {k: v.encode() for k, v in files.items()})


def both(gm: str, km: str) -> Files:
    return {"geometricModel.m": gm, "kinematicModel.m": km}


def gm_only(update: str = UPDATE_SWITCH, base: str = BASE_WHILE, **options: str) -> Files:
    return {"geometricModel.m": geometric_model(update, base, **options)}


def km_only(jacobian: str, **options: str) -> Files:
    return {"kinematicModel.m": kinematic_model(jacobian, **options)}


CORRECT: dict[str, Files] = {
    "loops": both(geometric_model(UPDATE_SWITCH, BASE_WHILE), kinematic_model(JACOBIAN_SKEW)),
    "vectorised": both(geometric_model(UPDATE_VECTORISED, base_with()),
                       kinematic_model(JACOBIAN_VECTORISED)),
    "recursive": both(geometric_model(UPDATE_HELPERS, BASE_RECURSIVE, private=JOINT_MOTION,
                                      local=ROTZ_RAD),
                      kinematic_model(JACOBIAN_RECURSIVE, private=COLUMNS)),
    "backslash": both(geometric_model(update_with(RZ), BASE_DIVIDED),
                      kinematic_model(JACOBIAN_BACKSLASH)),
}
"""Right submissions, each written another way."""

EVERY_REVOLUTE = "self.jointType(i) == 0 || true"
MISTAKEN: dict[str, tuple[Files, str | tuple[str, ...], str]] = {
    # name: (files, the method(s) wrong, the code they must be given)
    "transposed_rotation": (gm_only(base=base_with(after="bTk(1:3, 1:3) = bTk(1:3, 1:3)';")),
                            "getTransformWrtBase", "transposed_rotation"),
    "inverse": (gm_only(base=base_with(after="bTk = inv(bTk);")), "getTransformWrtBase",
                "inverse"),
    "degrees_as_radians": (gm_only(update_with(
        "t = q(i) * 180 / pi; A = [cos(t) -sin(t) 0 0; sin(t) cos(t) 0 0; 0 0 1 0; 0 0 0 1];"
    )), "updateDirectGeometry", "degrees_as_radians"),
    "radians_as_degrees": (gm_only(update_with(
        "A = [cosd(q(i)) -sind(q(i)) 0 0; sind(q(i)) cosd(q(i)) 0 0; 0 0 1 0; 0 0 0 1];")),
        "updateDirectGeometry", "radians_as_degrees"),
    "prismatic_along_parent_axis": (gm_only(update_with(
        RZ, prismatic="A = eye(4);", product="self.iTj_0(:,:,i) * A + "
        "[zeros(3), [0; 0; q(i) * (self.jointType(i) == 1)]; 0 0 0 0]")),
        "updateDirectGeometry", "prismatic_along_parent_axis"),
    "q_on_wrong_side": (gm_only(update_with(RZ, product="A * self.iTj_0(:,:,i)")),
                        "updateDirectGeometry", "q_on_wrong_side"),
    "joint_type": (gm_only(update_with(RZ, test=EVERY_REVOLUTE)), "updateDirectGeometry",
                   "joint_type"),
    "joint_sign": (gm_only(update_with(
        "A = [cos(q(i)) sin(q(i)) 0 0; -sin(q(i)) cos(q(i)) 0 0; 0 0 1 0; 0 0 0 1];")),
        "updateDirectGeometry", "joint_sign"),
    "reversed_product": (gm_only(base=base_with("bTk = self.iTj(:,:,i) * bTk;")),
                         "getTransformWrtBase", "reversed_product"),
    "other_frame": (gm_only(base=base_with(last="k - 1")), "getTransformWrtBase",
                    "other_frame"),
    "rows_swapped": (km_only(jacobian_with(after="self.J = [self.J(4:6, :); self.J(1:3, :)];")),
                     "updateJacobian", "rows_swapped"),
    "wrong_projection": (km_only(jacobian_with(
        after="R = bTe(1:3, 1:3); self.J = [R' * self.J(1:3, :); R' * self.J(4:6, :)];")),
        "updateJacobian", "wrong_projection"),
    "column_sign": (km_only(jacobian_with(after="self.J(:, 1) = -self.J(:, 1);")),
                    "updateJacobian", "column_sign"),
    "columns_permuted": (km_only(jacobian_with(
        after="self.J = self.J(:, end:-1:1);")), "updateJacobian", "columns_permuted"),
    "jacobian_of_other_frame": (km_only(jacobian_with(end_frame="n - 1", joints="n - 1")),
                                "updateJacobian", "other_frame"),
    "hard_coded_robot": (gm_only(update_with(RZ, joints="7")), "updateDirectGeometry",
                         "hard_coded_robot"),
    "hard_coded_jacobian": (km_only(jacobian_with(joints="7")), "updateJacobian",
                            "hard_coded_robot"),
    "not_implemented_geometry": (gm_only(update="% TODO"), "updateDirectGeometry",
                                 "not_implemented"),
    "not_implemented_base": (gm_only(base="% TODO: bTk"), "getTransformWrtBase",
                             "not_implemented"),
    "not_implemented_jacobian": (km_only("% TODO"), "updateJacobian", "not_implemented"),
    "not_implemented_identity": (gm_only(base="bTk = eye(4);"), "getTransformWrtBase",
                                 "not_implemented"),
    "runtime_error": (km_only(jacobian_with("self.J(:, j) = [z; skew(z) * (pe - p)];")),
                      "updateJacobian", "runtime_error"),
    "wrong_signature_constructor": (gm_only(constructor=GM_CONSTRUCTOR.replace(
        "(iTj_0, jointType)", "(iTj_0)").replace("nargin > 1", "true").replace(
        "self.jointType = jointType;", "self.jointType = zeros(1, size(iTj_0, 3));")),
        ("updateDirectGeometry", "getTransformWrtBase"), "wrong_signature"),
    "wrong_signature_tool": (gm_only(constructor=GM_CONSTRUCTOR.replace(
        "(iTj_0, jointType)", "(iTj_0, jointType, eTt)").replace("nargin > 1", "true").replace(
        "self.q = zeros", "self.iTj_0(:, :, end + 1) = eTt; self.q = zeros")),
        ("updateDirectGeometry", "getTransformWrtBase"), "wrong_signature"),
    "wrong_signature_method": (gm_only(
        update=UPDATE_SWITCH.replace("self.q = q;", "q = self.q;"),
        update_signature="updateDirectGeometry(self)"), "updateDirectGeometry",
        "wrong_signature"),
    "not_explained": (km_only(jacobian_with("self.J(:, j) = [z; cross(pe - p, z)];")),
                      "updateJacobian", "not_explained"),
}
"""Submissions with one mistake each, in one method; the others are right."""

SKEW = "function S = skew(v)\n    S = [0 -v(3) v(2); v(3) 0 -v(1); -v(2) v(1) 0];\nend\n"
"""A helper the course template provides (``--helpers``)."""
PARSE_ERROR = {"geometricModel.m": geometric_model(UPDATE_SWITCH, "bTk = [1 2;\n")}
"""A file Octave cannot parse: an unclosed bracket."""
