"""Reading the files other stages wrote: a damaged file is named, with what is wrong and what to do.

Every reader of a stage's output goes through `load_or_name` (any loader: numpy, pickle, torch, SB3, csv) or
`read_json_object` (a JSON manifest), passing its own `PipelineError` class and the advice that fixes the file
(usually: rerun the stage that writes it). A loader that fails the way an empty, truncated or foreign file makes
it fail becomes that error; the stage prints its message instead of a traceback.
"""

import json
import pickle
import struct
import zipfile
import zlib
from collections.abc import Callable
from pathlib import Path
from typing import TypeVar

from pipeline.errors import PipelineError

T = TypeVar("T")

DAMAGE = (OSError, EOFError, ValueError, RuntimeError, AssertionError, KeyError, IndexError, TypeError,
          AttributeError, pickle.UnpicklingError, zipfile.BadZipFile, zlib.error, struct.error)
"""What loaders raise on a damaged file: `EOFError` (an empty pickle or torch file; uncaught, click would print
a bare "Aborted."), `UnpicklingError` (garbage), `BadZipFile` / `zlib.error` / `RuntimeError` (a truncated
archive), `AssertionError` (SB3: an archive without its data), `ValueError` (numpy: a pickled array; a decoding
error), and the lookups a loader makes in what it read."""
JSON_TYPES = {dict: "object", list: "array", str: "string", int: "number", float: "number", bool: "boolean",
              type(None): "null"}


def describe(problem: BaseException, limit: int = 160) -> str:
    """`Type: first line of the message`, cut to `limit` characters."""
    lines = str(problem).strip().splitlines()
    text = lines[0] if lines else ""
    text = text if len(text) <= limit else text[: limit - 3] + "..."
    return f"{type(problem).__name__}: {text}" if text else type(problem).__name__


def load_or_name(path: Path, load: Callable[[Path], T], error: type[PipelineError], advice: str,
                 what: str = "unreadable, truncated or not the expected format") -> T:
    """`load(path)`; a failure of `DAMAGE` raises `error` naming `path`, `what` is wrong, the loader's own
    words and `advice`. A `PipelineError` raised by `load` (a check of what it read) passes unchanged."""
    try:
        return load(Path(path))
    except PipelineError:
        raise
    except DAMAGE as problem:
        raise error(f"{path}: {what} ({describe(problem)}); {advice}") from None


def _read_json(path: Path):
    return json.loads(path.read_bytes().decode("utf-8"))


def require_keys(content: dict, keys: tuple[str, ...], path: Path, error: type[PipelineError], advice: str) -> None:
    """`error` listing the `keys` that `content` (read from `path`) lacks."""
    missing = [key for key in keys if key not in content]
    if missing:
        raise error(f"{path}: missing keys {missing}; {advice}")


def read_json_object(path: Path, error: type[PipelineError], advice: str, required: tuple[str, ...] = ()) -> dict:
    """The JSON object in `path`; not UTF-8, not JSON, another JSON type or a missing `required` key raises
    `error` naming the file."""
    content = load_or_name(path, _read_json, error, advice, "not valid JSON")
    if not isinstance(content, dict):
        kind = JSON_TYPES.get(type(content), type(content).__name__)
        raise error(f"{path}: holds a JSON {kind}, expected an object; {advice}")
    require_keys(content, required, path, error, advice)
    return content
