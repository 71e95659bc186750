"""The page's files without a browser: its JavaScript passes eslint (from npm), its colours
pass WCAG AA contrast, and every vendored library ships with its licence and pinned version."""

from __future__ import annotations

import json
import re
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

from tests.npm import npm_install

ROOT = Path(__file__).resolve().parents[2]
STATIC = ROOT / "service" / "static"
HERE = Path(__file__).resolve().parent


@pytest.fixture(scope="module")
def eslint(tmp_path_factory) -> Path:
    work = npm_install(tmp_path_factory.mktemp("eslint"), "eslint@9", "@eslint/js@9",
                       "globals@16")
    shutil.copy(HERE / "eslint.config.mjs", work / "eslint.config.mjs")
    return work


def run_eslint(work: Path, source: Path) -> subprocess.CompletedProcess[str]:
    """eslint 9 lints only files below its config: a copy of ``source`` goes there."""
    shutil.copy(source, work / source.name)
    return subprocess.run([str(work / "node_modules/.bin/eslint"), "--max-warnings", "0",
                           source.name], cwd=work, capture_output=True, text=True,
                          timeout=120, check=False)


def test_the_page_script_passes_eslint(eslint):
    result = run_eslint(eslint, STATIC / "app.js")
    assert result.returncode == 0, result.stdout + result.stderr


def test_eslint_can_fail(eslint, tmp_path):
    bad = tmp_path / "bad.js"
    bad.write_text("let unused = 1;\nif (window.x == 2) { undefinedThing(); }\n")
    result = run_eslint(eslint, bad)
    assert result.returncode == 1 and "no-undef" in result.stdout


def luminance(hex_colour: str) -> float:
    """WCAG 2 relative luminance of '#rrggbb'."""
    channels = [int(hex_colour[i:i + 2], 16) / 255 for i in (1, 3, 5)]
    linear = [c / 12.92 if c <= 0.03928 else ((c + 0.055) / 1.055) ** 2.4 for c in channels]
    return 0.2126 * linear[0] + 0.7152 * linear[1] + 0.0722 * linear[2]


def contrast(a: str, b: str) -> float:
    high, low = sorted((luminance(a), luminance(b)), reverse=True)
    return (high + 0.05) / (low + 0.05)


def test_contrast_ratio_by_hand():
    assert contrast("#000000", "#ffffff") == pytest.approx(21.0)
    assert contrast("#777777", "#ffffff") == pytest.approx(4.48, abs=0.01)  # WebAIM's value


def test_text_colours_pass_wcag_aa():
    css = (STATIC / "style.css").read_text()
    colours = dict(re.findall(r"--([a-z]+):\s*(#[0-9a-fA-F]{6})", css))
    for name in ("text", "muted", "accent", "error", "x", "y", "z"):
        for background in ("background", "panel"):
            ratio = contrast(colours[name], colours[background])
            assert ratio >= 4.5, (name, background, round(ratio, 2))
    assert contrast(colours["background"], colours["accent"]) >= 4.5  # pressed buttons


def test_vendored_libraries_are_pinned_and_licensed():
    vendor = STATIC / "vendor"
    pins = json.loads((vendor / "package.json").read_text())["dependencies"]
    versions = dict(line.split() for line in (vendor / "VERSIONS").read_text().splitlines())
    assert versions == pins
    lock = json.loads((vendor / "package-lock.json").read_text())
    for name, version in pins.items():
        assert lock["packages"][f"node_modules/{name}"]["version"] == version
    for folder in ("three", "swagger-ui"):
        assert (vendor / folder / "LICENSE").stat().st_size > 500
    imports = re.findall(r"from \"(three[^\"]*)\"", (STATIC / "app.js").read_text())
    for module in imports:
        path = "three/three.module.js" if module == "three" else module
        assert (vendor / path).exists(), module


def test_the_wheel_ships_the_page(tmp_path):
    """A built wheel holds the page and the vendored files, not the vendoring tools."""
    result = subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-deps",
                             "-q", "-w", str(tmp_path), str(ROOT)],
                            timeout=300, capture_output=True, text=True, check=False)
    assert result.returncode == 0, result.stderr
    [wheel] = tmp_path.glob("*.whl")
    names = set(zipfile.ZipFile(wheel).namelist())
    for path in ("service/static/index.html", "service/static/app.js",
                 "service/static/style.css", "service/static/vendor/three/three.module.js",
                 "service/static/vendor/three/three.core.js",
                 "service/static/vendor/three/addons/controls/OrbitControls.js",
                 "service/static/vendor/three/LICENSE",
                 "service/static/vendor/swagger-ui/swagger-ui-bundle.js",
                 "service/static/vendor/swagger-ui/LICENSE",
                 "service/templates/gfm-math.lua"):
        assert path in names, path
    assert not any(name.endswith(("update.sh", "package.json")) for name in names)
