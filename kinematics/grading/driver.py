"""The Octave script that runs a submission's methods on every robot, and the reading of
what it prints.

One Octave start runs everything: for each run, ``geometricModel(iTj_0, jointType)``,
``updateDirectGeometry(q)`` (its ``iTj``), ``getTransformWrtBase(k)`` for every k (after
``iTj`` is set to the model's iTj(q), where the class lets it be), then ``kinematicModel(gm)``
and ``updateJacobian()`` (its ``J``) on the project's reference geometric model at the same q:
each method is judged on its own, not on the mistakes of another. Each call is announced
before it is made and its value or error printed after, one tab-separated line each, behind
a random tag that the submission's own printing does not carry.
"""

from __future__ import annotations

import re
import secrets
from collections.abc import Sequence
from dataclasses import dataclass
from importlib import resources
from pathlib import Path, PurePosixPath

import numpy as np

from ..forward import link_transforms
from .runs import Run

__all__ = ["BLOCKED", "CLASSES", "REFERENCE_GEOMETRIC_MODEL", "Call", "Observation",
           "Raised", "matlab_setup", "read_output", "reference_class", "write_driver"]

CLASSES = ("geometricModel", "kinematicModel")
"""The template's two classes (file stems)."""
REFERENCE_GEOMETRIC_MODEL = "gradingReferenceGeometricModel"
"""The reference geometricModel under its own name, given to the submission's kinematicModel."""
BLOCKED = ("system", "unix", "dos", "popen", "popen2", "fork", "exec", "kill", "urlread",
           "urlwrite", "webread", "webwrite", "websave", "web", "ftp", "exit", "quit",
           "input", "keyboard", "pause", "javaObject", "javaMethod", "python")
"""Functions graded code may not call: each is replaced by one that raises ``grader:blocked``
(``builtin`` still reaches the real one, inside the sandbox)."""
LARGEST_VALUE = 6 * 8 * 64
"""More numbers than this in one value are reported by size, not printed."""

Call = tuple[int, str, int]
"""(run index, method, k): k is getTransformWrtBase's argument, else 0."""


@dataclass(frozen=True)
class Raised:
    """An Octave error: its identifier, message, and where in the submission it happened
    (``file`` a name in the submission, ``line`` ≥ 1; empty and 0 when not in it, ``line`` 0
    when the call itself was refused)."""

    identifier: str
    message: str
    file: str
    line: int
    function: str


@dataclass(frozen=True)
class Observation:
    """What one call gave: a numeric ``value``, an ``error``, or ``other`` (the class and size
    of a value that is not a real matrix)."""

    value: np.ndarray | None = None
    error: Raised | None = None
    other: str | None = None


def reference_class(name: str) -> str:
    """The source of the project's reference class ``name`` (``geometricModel.m`` …)."""
    return (resources.files(__package__) / "matlab" / f"{name}.m").read_text()


def _renamed_reference() -> str:
    return reference_class("geometricModel").replace("geometricModel",
                                                     REFERENCE_GEOMETRIC_MODEL)


def _blocked(name: str) -> str:
    return (f"function varargout = {name}(varargin)\n"
            f"  error('grader:blocked', '{name} is not available in the grader: graded code "
            "runs with no shell, network, processes or keyboard');\nend\n")


def _number(x: float) -> str:
    return repr(float(x)).replace("inf", "Inf").replace("nan", "NaN")


def _stack(transforms: np.ndarray) -> str:
    """An (n, 4, 4) stack as Octave's 4x4xn."""
    values = " ".join(map(_number, transforms.transpose(1, 2, 0).ravel(order="F")))
    return f"reshape([{values}], 4, 4, {transforms.shape[0]})"


def matlab_setup(run: Run) -> str:
    """MATLAB lines that build a run's robot and q (a student repeats the call with them)."""
    codes = " ".join(map(str, run.joint_codes))
    q = "; ".join(map(_number, run.q))
    return (f"iTj_0 = {_stack(run.chain.zero_transforms)};\njointType = [{codes}];\n"
            f"q = [{q}];")


def _run_literal(run: Run) -> str:
    codes = " ".join(map(str, run.joint_codes))
    q = "; ".join(map(_number, run.q))
    return (f"struct('iTj_0', {_stack(run.chain.zero_transforms)}, 'jointType', [{codes}], "
            f"'q', [{q}], 'iTj', {_stack(np.asarray(link_transforms(run.chain, run.q)))})")


_FUNCTIONS = r"""
function emit_(tag, r, method, k, value)
  if ~(isnumeric(value) || islogical(value)) || ~isreal(value) || numel(value) > __LARGEST__
    builtin('printf', '%s\t%d\t%s\t%d\tother\t%s %s\n', tag, r, method, k, class(value), ...
            mat2str(size(value)));
  else
    builtin('printf', '%s\t%d\t%s\t%d\tvalue\t%s\t%s\n', tag, r, method, k, ...
            builtin('sprintf', '%d ', size(value)), builtin('sprintf', '%.17g ', double(value)));
  end
end

function fail_(tag, r, method, k, err, submission)
  file = ''; line = 0; name = '';
  for s = err.stack'
    if strncmp(s.file, submission, numel(submission))
      [~, stem, ext] = fileparts(s.file); file = [stem ext]; line = s.line; name = s.name;
      break
    end
  end
  message = regexprep(err.message, '\s+', ' ');
  builtin('printf', '%s\t%d\t%s\t%d\terror\t%s\t%s\t%d\t%s\t%s\n', tag, r, method, k, ...
          err.identifier, file, line, name, message);
end

function call_(tag, r, method, k)
  builtin('printf', '%s\t%d\t%s\t%d\tcall\n', tag, r, method, k);
end
""".replace("__LARGEST__", str(LARGEST_VALUE))

_BODY = r"""
warning('off', 'all');
here = pwd;
submission = fullfile(here, 'submission');
addpath(fullfile(here, 'grader'));
addpath(fullfile(here, 'blocked'));
addpath(submission);
for r = 1:numel(runs)
  run = runs{r};
  n = numel(run.jointType);
  if has_gm
    call_(tag, r, 'geometricModel', 0);
    try
      gm = geometricModel(run.iTj_0, run.jointType);
      call_(tag, r, 'updateDirectGeometry', 0);
      try
        gm.updateDirectGeometry(run.q);
        emit_(tag, r, 'updateDirectGeometry', 0, gm.iTj);
      catch err
        fail_(tag, r, 'updateDirectGeometry', 0, err, submission);
      end
      try
        gm.iTj = run.iTj;  % getTransformWrtBase judged on the right iTj(q)
      catch
      end
      for k = 1:n
        call_(tag, r, 'getTransformWrtBase', k);
        try
          emit_(tag, r, 'getTransformWrtBase', k, gm.getTransformWrtBase(k));
        catch err
          fail_(tag, r, 'getTransformWrtBase', k, err, submission);
        end
      end
    catch err
      fail_(tag, r, 'geometricModel', 0, err, submission);
    end
  end
  if has_km
    reference = __REFERENCE__(run.iTj_0, run.jointType);
    reference.updateDirectGeometry(run.q);
    call_(tag, r, 'kinematicModel', 0);
    try
      km = kinematicModel(reference);
      call_(tag, r, 'updateJacobian', 0);
      try
        km.updateJacobian();
        emit_(tag, r, 'updateJacobian', 0, km.J);
      catch err
        fail_(tag, r, 'updateJacobian', 0, err, submission);
      end
    catch err
      fail_(tag, r, 'kinematicModel', 0, err, submission);
    end
  end
end
builtin('printf', '%s\t0\tdone\t0\tdone\n', tag);
""".replace("__REFERENCE__", REFERENCE_GEOMETRIC_MODEL)


def write_driver(folder: Path, runs: Sequence[Run], present: Sequence[str]) -> str:
    """Write ``driver.m``, the renamed reference and the blocked functions into ``folder``
    (the submission goes in ``folder/submission``); returns the tag of the output lines."""
    tag = "@" + secrets.token_hex(8)
    (folder / "grader").mkdir()
    (folder / "grader" / f"{REFERENCE_GEOMETRIC_MODEL}.m").write_text(_renamed_reference())
    (folder / "blocked").mkdir()
    for name in BLOCKED:
        (folder / "blocked" / f"{name}.m").write_text(_blocked(name))
    literals = ",\n  ".join(_run_literal(run) for run in runs)
    flags = (f"has_gm = {str('geometricModel' in present).lower()};\n"
             f"has_km = {str('kinematicModel' in present).lower()};\n")
    (folder / "driver.m").write_text(
        f"1;\n{_FUNCTIONS}\ntag = '{tag}';\n{flags}runs = {{\n  {literals}\n}};\n{_BODY}")
    return tag


def _matrix(size_text: str, values_text: str) -> np.ndarray:
    shape = tuple(int(d) for d in size_text.split())
    values = np.array([float(v) for v in values_text.split()], dtype=float)
    return values.reshape(shape, order="F") if values.size == np.prod(shape) else values


@dataclass(frozen=True)
class Output:
    """The calls' results, the last call started (the one running if the run was stopped)
    and whether the driver reached its end."""

    observations: dict[Call, Observation]
    last_call: Call | None
    finished: bool


_PARSE_ERROR = re.compile(r"near line (\d+) of file (\S+)")


def _raised(fields: list[str]) -> Raised:
    """An error line; a parse error's file and line are read from its message."""
    message, file, line = "\t".join(fields[9:]), fields[6], int(fields[7])
    parse = _PARSE_ERROR.search(message)
    if not file and parse:
        file, line = PurePosixPath(parse.group(2)).name, int(parse.group(1))
        message = message.replace(parse.group(2), file)
    return Raised(fields[5], message, file, max(line, 0), fields[8])


def read_output(text: str, tag: str) -> Output:
    """The tagged lines of the driver's output; everything else (the submission's own
    printing, Octave's warnings) is ignored."""
    observations: dict[Call, Observation] = {}
    last: Call | None = None
    finished = False
    for line in text.splitlines():
        fields = line.split("\t")
        if fields[0] != tag or len(fields) < 5:
            continue
        call: Call = (int(fields[1]), fields[2], int(fields[3]))
        kind = fields[4]
        if kind == "done":
            finished = True
        elif kind == "call":
            last = call
        elif kind == "value" and len(fields) >= 7:
            observations[call] = Observation(value=_matrix(fields[5], fields[6]))
        elif kind == "other" and len(fields) >= 6:
            observations[call] = Observation(other=fields[5])
        elif kind == "error" and len(fields) >= 10:
            observations[call] = Observation(error=_raised(fields))
    return Output(observations, last, finished)
