"""Stable content hashes of configurations and files (what a resumed run or a dataset must match)."""

import hashlib
import json

from pydantic import BaseModel


def config_hash(**parts: BaseModel | dict | str | int | float) -> str:
    """SHA-256 (hex, 16 chars) of the canonical JSON of the named parts."""
    canonical = {
        name: part.model_dump(mode="json") if isinstance(part, BaseModel) else part for name, part in parts.items()
    }
    text = json.dumps(canonical, sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()[:16]
