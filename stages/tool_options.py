"""Parsing the evaluation tools' shared command-line options (not imported by any stage)."""

import typer
from pydantic import BaseModel, ValidationError

from pipeline.params import ParamsError


def parse_numbers(text: str | None, kind: type, hint: str) -> tuple | None:
    """Comma-separated numbers of `kind` (int or float; None stays None), or a usage error naming `hint`."""
    if text is None:
        return None
    try:
        return tuple(kind(part) for part in text.split(",") if part.strip())
    except ValueError:
        what = "integers" if kind is int else "numbers"
        raise typer.BadParameter(f"expected comma-separated {what}, got {text!r}", param_hint=hint) from None


def parse_seeds(text: str | None, hint: str = "--eval-seeds") -> tuple[int, ...] | None:
    """Comma-separated integers (None stays None), or a usage error naming `hint`."""
    return parse_numbers(text, int, hint)


def validated(model: type[BaseModel], given: dict, command: str):
    """`model` from the options that were given (None: left to its default); an error names the command."""
    try:
        return model.model_validate({key: value for key, value in given.items() if value is not None})
    except ValidationError as error:
        raise ParamsError(f"{command} options: {error}") from None
