"""The base of every validated parameter model: unknown keys are errors, a bool is no number."""

from __future__ import annotations

import typing
from collections.abc import Mapping
from typing import Any

from pydantic import (
    BaseModel,
    ConfigDict,
    ValidationInfo,
    field_validator,
)


def _admits_bool(annotation: Any) -> bool:
    """True if a field's annotation lets a bool through (bool, Any, or a type holding one), or
    holds a model, which checks its own fields."""
    if annotation is bool or annotation is Any:
        return True
    if isinstance(annotation, type) and issubclass(annotation, BaseModel):
        return True
    return any(_admits_bool(arg) for arg in typing.get_args(annotation))


def _holds_bool(value: Any) -> bool:
    if isinstance(value, bool):
        return True
    if isinstance(value, (list, tuple)):
        return any(_holds_bool(item) for item in value)
    if isinstance(value, Mapping):
        return any(_holds_bool(item) for item in value.values())
    return False


def reject_bools_for_numbers(model: type[BaseModel], value: Any, info: ValidationInfo) -> Any:
    """`true` is not a number: a bool given to a field (or a list field) that takes no bool is
    an error, not 1.0. Nested models check their own fields."""
    field = model.model_fields.get(info.field_name or "")
    if field is not None and _holds_bool(value) and not _admits_bool(field.annotation):
        raise ValueError(f"expected a number, found {value!r} (a bool)")
    return value


class PluginParams(BaseModel):
    """Base of every plugin's parameter model: unknown keys are errors, values are checked.

    Every float is finite (inf and nan are refused) unless its field says otherwise with
    ``Field(allow_inf_nan=True)``; a bool is refused where a number is expected."""

    # defer_build: a model's validator is built at its first validation, not when its module is
    # imported (aga-studio plugins imports every plugin module: ~56 models)
    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False,
                              defer_build=True)

    @field_validator("*", mode="before")
    @classmethod
    def _no_bools_for_numbers(cls, value: Any, info: ValidationInfo) -> Any:
        return reject_bools_for_numbers(cls, value, info)
