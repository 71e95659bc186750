"""Which characters of the user's text each TeX engine prints, so that one ``.tex`` compiles
with pdfLaTeX (Overleaf's default), XeLaTeX and LuaLaTeX.

pdfLaTeX reads UTF-8 through ``inputenc`` and prints the Latin letters of the T1 encoding
(:data:`PDFLATEX_RANGES`, measured with TeX Live 2022: every character of U+00A0-U+024F set
alone, the ones that stopped pdfLaTeX left out). Greek letters and a few symbols are mapped to
math symbols with ``newunicodechar`` (:data:`MATH_CHARACTERS`), under every engine, so all
three print them alike. Any other character needs LuaLaTeX, whose font fallback (DejaVu)
prints it; the ``.tex`` then says so on its first line.
"""

from __future__ import annotations

from collections.abc import Iterable

PDFLATEX_RANGES = ((0x20, 0x7E), (0xA0, 0x125), (0x128, 0x137), (0x139, 0x13E), (0x141, 0x148),
                   (0x14A, 0x165), (0x168, 0x17E), (0x1CD, 0x1D4), (0x1E2, 0x1E3),
                   (0x1E6, 0x1EB), (0x1F0, 0x1F0), (0x1F4, 0x1F5), (0x218, 0x21B),
                   (0x232, 0x233), (0x237, 0x237))

_GREEK_LOWER = ["alpha", "beta", "gamma", "delta", "epsilon", "zeta", "eta", "theta", "iota",
                "kappa", "lambda", "mu", "nu", "xi", "o", "pi", "rho", "varsigma", "sigma", "tau",
                "upsilon", "phi", "chi", "psi", "omega"]
_GREEK_UPPER = {"Γ": r"\Gamma", "Δ": r"\Delta", "Θ": r"\Theta", "Λ": r"\Lambda", "Ξ": r"\Xi",
                "Π": r"\Pi", "Σ": r"\Sigma", "Υ": r"\Upsilon", "Φ": r"\Phi", "Ψ": r"\Psi",
                "Ω": r"\Omega"}
_LATIN_LOOKING_UPPER = dict(zip("ΑΒΕΖΗΙΚΜΝΟΡΤΧ", "ABEZHIKMNOPTX", strict=True))

MATH_CHARACTERS: dict[str, str] = {
    **{chr(0x3B1 + k): ("o" if name == "o" else f"\\{name}")
       for k, name in enumerate(_GREEK_LOWER)},
    **_GREEK_UPPER,
    **{greek: f"\\mathrm{{{latin}}}" for greek, latin in _LATIN_LOOKING_UPPER.items()},
    "ϑ": r"\vartheta", "ϕ": r"\phi", "ϵ": r"\epsilon", "ϖ": r"\varpi", "ϱ": r"\varrho",
    "−": "-", "≤": r"\leq", "≥": r"\geq", "≠": r"\neq", "≈": r"\approx", "∞": r"\infty",
    "→": r"\rightarrow", "←": r"\leftarrow", "′": r"\prime", "∂": r"\partial",
    "∇": r"\nabla", "√": r"\surd",
}
"""Characters set as math under every engine: the Greek alphabet and common symbols beyond
Latin-1 (Latin-1's own, such as ° and ×, print as text under all three)."""


def pdflatex_prints(character: str) -> bool:
    """Whether pdfLaTeX prints ``character`` with the report's preamble."""
    if character in MATH_CHARACTERS:
        return True
    code = ord(character)
    return any(low <= code <= high for low, high in PDFLATEX_RANGES)


def math_characters(texts: Iterable[str]) -> dict[str, str]:
    """The characters of ``texts`` that the preamble maps to math, with their math."""
    used = set().union(*(set(text) for text in texts))
    return {c: f"\\ensuremath{{{MATH_CHARACTERS[c]}}}" for c in sorted(used)
            if c in MATH_CHARACTERS}


def needs_lualatex(texts: Iterable[str]) -> str | None:
    """The first character of ``texts`` that pdfLaTeX cannot print, or None."""
    return next((c for text in texts for c in text if not pdflatex_prints(c)), None)
