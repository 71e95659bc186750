"""Compile a LaTeX report to PDF with the system's LuaLaTeX, without shell escape (the PDF
engine ``lualatex``).

LuaLaTeX rather than pdfLaTeX: names may hold any Unicode character, and LuaLaTeX takes them
from OpenType fonts (Latin Modern, with Debian's DejaVu for what it lacks). A character that no
font has is reported by TeX as a "Missing character"; :func:`compile_tex` turns that into
:class:`MissingCharacterError`, naming the character and the field.
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import tempfile
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

from service.reports.engines import EngineMissingError, MissingCharacterError, PdfError, field_of

ENGINE = "lualatex"
INSTALL_HINT = ("install TeX Live with LuaLaTeX and the DejaVu fonts, e.g. on Debian or Ubuntu: "
                "apt-get install texlive-luatex texlive-latex-recommended texlive-pictures "
                "lmodern fonts-dejavu-core")
_RUNS = 3
_RERUN = re.compile(r"Rerun (LaTeX|to get)")
FONTS = "Latin Modern, DejaVu Serif, DejaVu Sans"
_MISSING = re.compile(r"Missing character: There is no (.+?) \(U\+([0-9A-F]{4,6})\)")


@dataclass(frozen=True)
class Compiled:
    pdf: bytes
    log: str

    def overfull_boxes(self) -> list[float]:
        """Widths (pt) by which boxes stick out, from the TeX log."""
        return [float(w) for w in re.findall(r"Overfull \\[hv]box \(([\d.]+)pt too", self.log)]


def compile_tex(tex: str, *, fields: Mapping[str, str] | None = None,
                timeout: float = 180.0, program: str = ENGINE) -> Compiled:
    """The PDF of ``tex`` and TeX's log. The TeX ``program`` (LuaLaTeX; pdflatex and xelatex
    compile the same file) runs in a scratch folder with shell escape off and kpathsea's
    paranoid file access (no reading or writing outside that folder by name). ``fields``
    (name -> the user's text) lets a missing character be traced to the field that holds
    it."""
    engine = shutil.which(program)
    if engine is None:
        raise EngineMissingError(f"the PDF engine {program} is not installed (not on PATH): "
                                 f"{INSTALL_HINT}; or use the engine typst, which needs "
                                 "nothing installed")
    with tempfile.TemporaryDirectory(prefix="kinematics-report-") as folder:
        source = Path(folder, "report.tex")
        source.write_text(tex, encoding="utf-8")
        env = {**os.environ, "openin_any": "p", "openout_any": "p", "shell_escape": "f"}
        command = [engine, "--no-shell-escape", "--interaction=nonstopmode", "--halt-on-error",
                   "--file-line-error", source.name]
        pdf, log_file = Path(folder, "report.pdf"), Path(folder, "report.log")
        for _ in range(_RUNS):  # again while references or table widths settle
            try:
                result = subprocess.run(command, cwd=folder, env=env, capture_output=True,
                                        timeout=timeout, stdin=subprocess.DEVNULL, check=False)
            except subprocess.TimeoutExpired as exc:
                raise PdfError(f"{program} did not finish within {timeout:.0f} s") from exc
            log = log_file.read_text("utf-8", "replace") if log_file.exists() else ""
            if result.returncode != 0 or not pdf.exists():
                lines = result.stdout.decode("utf-8", "replace").strip().splitlines()[-15:]
                raise PdfError(f"{program} failed:\n" + "\n".join(lines))
            if not _RERUN.search(log):
                break
        missing = _MISSING.search(log)
        if missing:
            character = chr(int(missing.group(2), 16))
            raise MissingCharacterError(character, field_of(character, fields), FONTS)
        return Compiled(pdf.read_bytes(), log)


def compile_pdf(tex: str, *, fields: Mapping[str, str] | None = None,
                timeout: float = 180.0) -> bytes:
    """The PDF of ``tex`` (see :func:`compile_tex`)."""
    return compile_tex(tex, fields=fields, timeout=timeout).pdf
