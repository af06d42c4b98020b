"""Base class shared by every parameter model."""

import typing

from pydantic import BaseModel, ConfigDict, ValidationInfo, field_validator


def _admits_bool(annotation: object) -> bool:
    """Whether a field annotation accepts booleans anywhere (bool itself, or inside a union or container)."""
    if annotation is bool:
        return True
    if typing.get_origin(annotation) is typing.Literal:
        return any(isinstance(arg, bool) for arg in typing.get_args(annotation))
    return any(_admits_bool(arg) for arg in typing.get_args(annotation))


def _holds_bool(value: object) -> bool:
    if isinstance(value, bool):
        return True
    if isinstance(value, (list, tuple)):
        return any(_holds_bool(item) for item in value)
    if isinstance(value, dict):
        return any(_holds_bool(item) for item in value.values())
    return False


class StrictModel(BaseModel):
    """Frozen, closed parameter model: unknown keys are errors, values cannot be mutated after load, floats
    must be finite (NaN and inf are refused: every range check is false for NaN), and a number field refuses
    `true`/`false` (which Python would read as 1/0)."""

    model_config = ConfigDict(frozen=True, extra="forbid", use_attribute_docstrings=True, allow_inf_nan=False)

    @field_validator("*", mode="before")
    @classmethod
    def _numbers_are_not_booleans(cls, value: object, info: ValidationInfo) -> object:
        annotation = cls.model_fields[info.field_name].annotation
        if isinstance(value, dict) and typing.get_origin(annotation) is not dict:
            return value  # a nested section: its own model checks its fields
        if _holds_bool(value) and not _admits_bool(annotation):
            raise ValueError("expected a number, got a boolean (true/false)")
        return value
