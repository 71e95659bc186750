"""A student's submission: the ``.m`` files of a folder, a zip or a list of files.

Only ``.m`` files are taken, by their base name, from the folder that holds the template's
classes (the shallowest one; students often hand in the whole template folder). Sizes and
counts are bounded before anything is read in full, so a zip bomb is refused, not unpacked.
"""

from __future__ import annotations

import io
import zipfile
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from pathlib import Path, PurePosixPath

from ..exceptions import SubmissionError
from .driver import CLASSES

__all__ = [
    "MAX_FILES",
    "MAX_TOTAL_BYTES",
    "Submission",
    "SubmissionError",
    "class_folders",
    "is_class_folder",
    "submission_from_files",
    "submission_from_folder",
    "submission_from_path",
    "submission_from_zip",
]

MAX_FILES = 64
"""The most ``.m`` files a submission may hold."""
MAX_TOTAL_BYTES = 1 << 20
"""The most bytes of ``.m`` files a submission may hold, unpacked."""


@dataclass(frozen=True)
class Submission:
    """A named set of ``.m`` files (base name -> text)."""

    name: str
    files: Mapping[str, str]

    @property
    def classes(self) -> tuple[str, ...]:
        """Which of the template's classes it holds."""
        return tuple(stem for stem in CLASSES if f"{stem}.m" in self.files)


def _chosen(paths: Iterable[PurePosixPath]) -> list[PurePosixPath]:
    """The ``.m`` files beside the shallowest class file (all, if none is a class file)."""
    m_files = [p for p in paths if p.suffix == ".m" and not p.name.startswith(".")
               and "__MACOSX" not in p.parts]
    classes = [p for p in m_files if p.stem in CLASSES]
    if not classes:
        return m_files
    home = min(classes, key=lambda p: (len(p.parts), str(p))).parent
    return [p for p in m_files if p.parent == home]


def _decoded(name: str, data: bytes) -> str:
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError:
        return data.decode("latin-1")


def submission_from_files(name: str, files: Mapping[str, bytes]) -> Submission:
    """A submission from named files, their count and sizes checked.

    Parameters
    ----------
    name : str
        Whose it is (the student, the folder).
    files : mapping of str to bytes
        Base names ending ``.m`` and their contents (UTF-8, else Latin-1).

    Returns
    -------
    Submission
        Its files, by base name.

    Raises
    ------
    SubmissionError
        No class file, a name that is not MATLAB's, too many or too large.
    """
    if len(files) > MAX_FILES:
        raise SubmissionError(f"{len(files)} files: at most {MAX_FILES} are graded",
                              location=("files",))
    total = sum(len(data) for data in files.values())
    if total > MAX_TOTAL_BYTES:
        raise SubmissionError(f"{total} bytes of .m files: at most {MAX_TOTAL_BYTES}",
                              location=("files",))
    texts = {}
    for i, (file_name, data) in enumerate(files.items()):
        base = PurePosixPath(file_name.replace("\\", "/")).name
        if not base.endswith(".m") or not base[:-2].isidentifier():
            raise SubmissionError(f"{file_name!r} is not a MATLAB file name (name.m)",
                                  location=("files", i))
        texts[base] = _decoded(base, data)
    if not any(f"{stem}.m" in texts for stem in CLASSES):
        raise SubmissionError("neither geometricModel.m nor kinematicModel.m is in the "
                              "submission", location=("files",))
    return Submission(name, texts)


def submission_from_zip(name: str, data: bytes) -> Submission:
    """A submission from a zip: the ``.m`` files beside its class files, sizes checked
    before anything is unpacked.

    Parameters
    ----------
    name : str
        Whose it is.
    data : bytes
        The zip.

    Returns
    -------
    Submission
        The zip's files beside its class files, by base name.

    Raises
    ------
    SubmissionError
        Not a zip, or its files as :func:`submission_from_files` refuses them.
    """
    try:
        archive = zipfile.ZipFile(io.BytesIO(data))
    except zipfile.BadZipFile as exc:
        raise SubmissionError(f"not a zip file: {exc}", location=("zip",)) from None
    with archive:
        infos = {PurePosixPath(info.filename): info for info in archive.infolist()
                 if not info.is_dir()}
        chosen = _chosen(infos)
        if sum(infos[p].file_size for p in chosen) > MAX_TOTAL_BYTES:
            raise SubmissionError(f"the zip's .m files unpack to more than {MAX_TOTAL_BYTES} "
                                  "bytes", location=("zip",))
        if len(chosen) > MAX_FILES:
            raise SubmissionError(f"{len(chosen)} files: at most {MAX_FILES} are graded",
                                  location=("zip",))
        try:
            files = {p.name: archive.read(infos[p]) for p in chosen}
        except (zipfile.BadZipFile, OSError, NotImplementedError) as exc:
            raise SubmissionError(f"the zip cannot be read: {exc}",
                                  location=("zip",)) from None
    return submission_from_files(name, files)


def submission_from_folder(folder: Path) -> Submission:
    """A submission from a folder (searched in depth for the class files)."""
    paths = [PurePosixPath(p.relative_to(folder).as_posix()) for p in folder.rglob("*.m")
             if p.is_file() and not p.is_symlink()]
    chosen = _chosen(paths)
    if len(chosen) > MAX_FILES:
        raise SubmissionError(f"{len(chosen)} files: at most {MAX_FILES} are graded")
    if sum((folder / p).stat().st_size for p in chosen) > MAX_TOTAL_BYTES:
        raise SubmissionError(f"more than {MAX_TOTAL_BYTES} bytes of .m files")
    return submission_from_files(folder.name, {p.name: (folder / p).read_bytes() for p in chosen})


def submission_from_path(path: str | Path) -> Submission:
    """A submission from a folder (searched in depth), a ``.zip`` or one ``.m`` file.

    Parameters
    ----------
    path : str or Path
        Where it is; the folder's (or file's) name names it.

    Returns
    -------
    Submission
        The files found there, by base name.

    Raises
    ------
    SubmissionError
        As :func:`submission_from_files` and :func:`submission_from_zip`.
    """
    path = Path(path)
    if path.is_dir():
        return submission_from_folder(path)
    if path.suffix == ".zip":
        return submission_from_zip(path.stem, path.read_bytes())
    return submission_from_files(path.stem, {path.name: path.read_bytes()})


def is_class_folder(path: Path) -> bool:
    """A folder of submissions: no class file at its top, but subfolders or zips."""
    return (path.is_dir() and not any((path / f"{stem}.m").is_file() for stem in CLASSES)
            and any(p.is_dir() or p.suffix == ".zip" for p in path.iterdir()))


def class_folders(path: Path) -> list[Path]:
    """The submissions of a class folder, by name."""
    return sorted(p for p in path.iterdir()
                  if (p.is_dir() or p.suffix == ".zip") and not p.name.startswith("."))
