"""Reading the JSON files other stages wrote, with errors that name the file and what is wrong."""

import json
from pathlib import Path


def read_json(path: Path, required: tuple[str, ...], error: type[ValueError], missing_hint: str) -> dict:
    """The JSON object in `path`; `error` names the file if it is missing, unparsable or lacks a `required` key."""
    path = Path(path)
    if not path.is_file():
        raise error(f"{path}: missing ({missing_hint})")
    try:
        content = json.loads(path.read_text())
    except json.JSONDecodeError as problem:
        raise error(f"{path}: not valid JSON ({problem})") from None
    missing = [key for key in required if not isinstance(content, dict) or key not in content]
    if missing:
        raise error(f"{path}: missing keys {missing}")
    return content
