"""The PDF engines by name, and why a PDF could not be made, whichever engine made it
(:mod:`.pdf`)."""

from __future__ import annotations

import unicodedata
from collections.abc import Mapping
from typing import Literal, get_args

PdfEngine = Literal["typst", "lualatex"]
ENGINES: tuple[str, ...] = get_args(PdfEngine)
DEFAULT_ENGINE: PdfEngine = "typst"



class PdfError(RuntimeError):
    """The PDF could not be made."""


class EngineMissingError(PdfError):
    """The engine asked for is not installed; the message says what to install."""


class MissingCharacterError(PdfError):
    """A character of the user's text is in none of the engine's fonts."""

    def __init__(self, character: str, field: str | None, fonts: str) -> None:
        self.character, self.field = character, field
        name = unicodedata.name(character, "unnamed character")
        where = f" in {field}" if field else ""
        super().__init__(f"the character {character!r} (U+{ord(character):04X} {name}){where} "
                         f"is in none of the report's fonts ({fonts}); remove it or replace it")


def field_of(character: str, fields: Mapping[str, str] | None) -> str | None:
    """The first field (name -> the user's text) that holds ``character``."""
    return next((name for name, text in (fields or {}).items() if character in text), None)
