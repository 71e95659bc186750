"""Submissions as handed in: a nested template folder, a zip (its __MACOSX and other folders
left out), loose files; refused, naming the part, when there is no class file, a name is
not MATLAB's, or a zip is broken, too many files or unpacks too large (before unpacking)."""

from __future__ import annotations

import io
import zipfile

import pytest

from kinematics.exceptions import KinematicsError, SubmissionError
from kinematics.grading import submission_from_files, submission_from_path, submission_from_zip
from kinematics.grading.submission import MAX_FILES, MAX_TOTAL_BYTES

GM = "classdef geometricModel < handle\nend\n"


def zipped(files: dict[str, bytes]) -> bytes:
    data = io.BytesIO()
    with zipfile.ZipFile(data, "w", zipfile.ZIP_DEFLATED) as archive:
        for name, content in files.items():
            archive.writestr(name, content)
    return data.getvalue()


def test_the_folder_beside_the_class_file_is_taken(tmp_path):
    home = tmp_path / "ada" / "template_MATLAB-assignment2"
    home.mkdir(parents=True)
    (home / "geometricModel.m").write_text(GM)
    (home / "skew.m").write_text("function S = skew(v)\nend\n")
    (tmp_path / "ada" / "old").mkdir()
    (tmp_path / "ada" / "old" / "main.m").write_text("% not graded\n")
    submission = submission_from_path(tmp_path / "ada")
    assert submission.name == "ada"
    assert sorted(submission.files) == ["geometricModel.m", "skew.m"]
    assert submission.classes == ("geometricModel",)


def test_a_zip_leaves_out_other_folders():
    submission = submission_from_zip("bob", zipped({"bob/geometricModel.m": GM.encode(),
                                         "__MACOSX/bob/._geometricModel.m": b"\0",
                                         "bob/notes.txt": b"hi"}))
    assert list(submission.files) == ["geometricModel.m"]
    assert issubclass(SubmissionError, KinematicsError)


@pytest.mark.parametrize(("make", "location"), [
    (lambda: submission_from_files("s", {"notes.m": b"x = 1;"}), ("files",)),
    (lambda: submission_from_files("s", {"geometricModel.m": b"", "a b.m": b""}), ("files", 1)),
    (lambda: submission_from_files("s", {f"f{i}.m": b"" for i in range(MAX_FILES + 1)}),
     ("files",)),
    (lambda: submission_from_files("s", {"geometricModel.m": b"%" * (MAX_TOTAL_BYTES + 1)}),
     ("files",)),
    (lambda: submission_from_zip("s", b"PK\x03\x04 broken"), ("zip",)),
    (lambda: submission_from_zip("s", zipped({"geometricModel.m": b"%" * (MAX_TOTAL_BYTES + 1)})),
     ("zip",)),
])
def test_what_cannot_be_graded_is_refused_at_its_part(make, location):
    with pytest.raises(SubmissionError) as refused:
        make()
    assert refused.value.location == location and refused.value.code == "submission"


def test_a_zip_bomb_is_refused_before_it_is_unpacked():
    """A 64 MB entry compresses to about 64 kB: its declared size refuses it, nothing is
    inflated."""
    data = io.BytesIO()
    with zipfile.ZipFile(data, "w", zipfile.ZIP_DEFLATED) as archive, \
            archive.open("geometricModel.m", "w", force_zip64=True) as entry:
        block = b"%" * (1 << 20)
        for _ in range(64):
            entry.write(block)
    with pytest.raises(SubmissionError, match="unpack to more than"):
        submission_from_zip("bomb", data.getvalue())
