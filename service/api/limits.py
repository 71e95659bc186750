"""Size limits of the request schema that the running settings set, not the code.

A field annotated with :class:`Limit` is bounded by a setting (``max_links``,
``max_configurations``, ...): validation reads the bound from the settings given as its
context (``validate_python(data, context=settings)``: the app answering), else from
:func:`current`; the OpenAPI document states the bound of the settings it was generated
under (:func:`using`). So ``create_app(Settings(...))``
governs what its schema accepts and documents, in every process that serves it.

A Limit validates by a Python call per value, which for a batch's rows is a call per
configuration (100,000 rows: 0.12-0.22 s of validation, 0.03 s with native bounds).
:func:`validator` gives a model's validator for given settings in which every Limit is the
schema's own constraint at the settings' bound (``max_length``, ``le``): the same errors,
but that a list both too long and with invalid items is refused for its length at once.
"""

from __future__ import annotations

from contextvars import ContextVar, Token
from dataclasses import dataclass
from functools import lru_cache
from typing import Any, Literal

from pydantic import BaseModel, GetCoreSchemaHandler, GetJsonSchemaHandler
from pydantic.json_schema import JsonSchemaValue
from pydantic_core import CoreSchema, PydanticKnownError, SchemaValidator, core_schema

from ..settings import Settings, get_settings

_CURRENT: ContextVar[Settings] = ContextVar("kinematics_settings")


def current() -> Settings:
    """The settings of the app validating or documenting now (else the environment's)."""
    try:
        return _CURRENT.get()
    except LookupError:
        return get_settings()


class using:  # noqa: N801 (used as ``with using(settings):``, like a function)
    """Validate (without a context) and document with ``settings``' limits inside the
    block."""

    __slots__ = ("settings", "token")
    token: Token[Settings]

    def __init__(self, settings: Settings) -> None:
        self.settings = settings

    def __enter__(self) -> None:
        self.token = _CURRENT.set(self.settings)

    def __exit__(self, *exc: object) -> None:
        _CURRENT.reset(self.token)


def settings_of(info: core_schema.ValidationInfo) -> Settings | None:
    """The settings a validation was given as its context, if it was (else None: then
    :func:`current`)."""
    context = info.context
    return context if isinstance(context, Settings) else None


@dataclass(frozen=True)
class Limit:
    """``Annotated[list[...] | str | int, Limit("max_links")]``: at most the setting's value
    (plus ``extra``, and at least ``floor``) items, characters, or as a number."""

    setting: str
    kind: Literal["items", "length", "value"] = "items"
    extra: int = 0
    floor: int = 0

    def __post_init__(self) -> None:
        _SETTINGS_READ.add(self.setting)

    def bound(self, settings: Settings | None = None) -> int:
        """The bound under ``settings`` (default: :func:`current`)."""
        return self.bound_of(getattr(settings or current(), self.setting))

    def bound_of(self, value: int) -> int:
        """The bound when the setting is ``value``."""
        return max(value + self.extra, self.floor)

    def _check(self, value: Any, info: core_schema.ValidationInfo) -> Any:
        context = info.context  # settings_of and bound, inline: this runs for every q
        settings = context if isinstance(context, Settings) else current()
        most = max(getattr(settings, self.setting) + self.extra, self.floor)
        if self.kind == "value":
            if value > most:
                raise PydanticKnownError("less_than_equal", {"le": most})
        elif len(value) > most:
            if self.kind == "length":
                raise PydanticKnownError("string_too_long", {"max_length": most})
            raise PydanticKnownError("too_long", {"field_type": "List", "max_length": most,
                                                  "actual_length": len(value)})
        return value

    def __get_pydantic_core_schema__(self, source: Any,
                                     handler: GetCoreSchemaHandler) -> CoreSchema:
        return core_schema.with_info_after_validator_function(self._check, handler(source))

    def __get_pydantic_json_schema__(self, schema: CoreSchema,
                                     handler: GetJsonSchemaHandler) -> JsonSchemaValue:
        json_schema = handler(schema)
        key = {"items": "maxItems", "length": "maxLength", "value": "maximum"}[self.kind]
        json_schema[key] = self.bound()
        return json_schema


_SETTINGS_READ: set[str] = set()
"""The settings some Limit reads (their values key :func:`validator`'s cache)."""

_NATIVE = {"items": ("list", "max_length"), "length": ("str", "max_length"),
           "value": ("int", "le")}
"""A Limit's kind: the schema type it bounds and that type's own constraint."""


def validator(model: type[BaseModel], settings: Settings) -> SchemaValidator:
    """``model``'s validator with every :class:`Limit` as the bounded schema's own constraint
    at ``settings``' bounds (a Limit on another schema stays a call); one per model and
    distinct bounds, found by one lookup for settings asked before."""
    found = _BY_SETTINGS.get((model, id(settings)))
    if found is not None and found[0] is settings:
        return found[1]
    built = _validator(model, tuple((name, getattr(settings, name))
                                    for name in sorted(_SETTINGS_READ)))
    if len(_BY_SETTINGS) >= 256:
        _BY_SETTINGS.clear()
    _BY_SETTINGS[model, id(settings)] = (settings, built)  # the settings kept: no id reused
    return built


_BY_SETTINGS: dict[tuple[type[BaseModel], int], tuple[Settings, SchemaValidator]] = {}
"""The validator last given for a model and a settings object (by identity)."""


@lru_cache(maxsize=256)
def _validator(model: type[BaseModel], values: tuple[tuple[str, int], ...]) -> SchemaValidator:
    return SchemaValidator(_native(model.__pydantic_core_schema__, dict(values)))


def _native(node: Any, values: dict[str, int]) -> Any:
    """A copy of the core schema ``node`` with its Limit validators made native (``values``:
    the settings they read)."""
    if isinstance(node, list):
        return [_native(item, values) for item in node]
    if not isinstance(node, dict):
        return node
    copy = {key: _native(value, values) for key, value in node.items()}
    check = copy["function"].get("function") if copy.get("type") == "function-after" else None
    limit = getattr(check, "__self__", None)
    if isinstance(limit, Limit) and getattr(check, "__func__", None) is Limit._check:
        inner = copy["schema"]
        kind, constraint = _NATIVE[limit.kind]
        if inner.get("type") == kind and constraint not in inner:
            return {**inner, constraint: limit.bound_of(values[limit.setting])}
    return copy
