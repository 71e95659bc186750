"""Compile a LaTeX report to PDF with a real TeX engine, without shell escape."""

from __future__ import annotations

import os
import shutil
import subprocess
import tempfile
from pathlib import Path

INSTALL_HINT = ("install TeX Live, e.g. on Debian or Ubuntu: apt-get install texlive-latex-base "
                "texlive-latex-recommended texlive-pictures lmodern")


class TexError(RuntimeError):
    """The PDF could not be made."""


class TexEngineMissingError(TexError):
    """No TeX engine on PATH."""


def find_engine() -> str | None:
    """Path of pdflatex, or None."""
    return shutil.which("pdflatex")


def compile_pdf(tex: str, *, timeout: float = 180.0) -> bytes:
    """The PDF of ``tex``. pdflatex runs in a scratch folder with shell escape off and
    kpathsea's paranoid file access (no reading or writing outside that folder by name)."""
    engine = find_engine()
    if engine is None:
        raise TexEngineMissingError(
            f"no TeX engine found (pdflatex is not on PATH): {INSTALL_HINT}")
    with tempfile.TemporaryDirectory(prefix="kinematics-report-") as folder:
        source = Path(folder, "report.tex")
        source.write_text(tex, encoding="utf-8")
        env = {**os.environ, "openin_any": "p", "openout_any": "p", "shell_escape": "f"}
        command = [engine, "-no-shell-escape", "-interaction=nonstopmode", "-halt-on-error",
                   "-file-line-error", source.name]
        try:
            result = subprocess.run(command, cwd=folder, env=env, capture_output=True,
                                    timeout=timeout, stdin=subprocess.DEVNULL, check=False)
        except subprocess.TimeoutExpired as exc:
            raise TexError(f"pdflatex did not finish within {timeout:.0f} s") from exc
        pdf = Path(folder, "report.pdf")
        if result.returncode != 0 or not pdf.exists():
            log = result.stdout.decode("utf-8", "replace").strip().splitlines()[-15:]
            raise TexError("pdflatex failed:\n" + "\n".join(log))
        return pdf.read_bytes()
