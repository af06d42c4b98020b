"""SB3's model.zip made a function of the trained model alone.

`PPO.save` stamps every zip member with the wall-clock time and writes, beside each pickled class, a
readable dump of its attributes that includes memory addresses (`<function ... at 0x7f...>`). Neither is
read back (SB3 loads classes from their `:serialized:` pickle). `make_reproducible` rewrites the archive
with a fixed member time and only the `:type:` and `:serialized:` entries of those classes.
"""

import json
import zipfile
from pathlib import Path

FIXED_TIME = (1980, 1, 1, 0, 0, 0)
"""The earliest time a zip member can carry."""
KEPT_CLASS_KEYS = (":type:", ":serialized:")


def _without_addresses(data: dict) -> dict:
    return {key: ({k: v for k, v in value.items() if k in KEPT_CLASS_KEYS}
                  if isinstance(value, dict) and ":serialized:" in value else value)
            for key, value in data.items()}


def make_reproducible(path: Path) -> None:
    """Rewrite the SB3 archive at `path` in place (same members, same order, same compression)."""
    path = Path(path)
    with zipfile.ZipFile(path) as source:
        members = [(info, source.read(info)) for info in source.infolist()]
    with zipfile.ZipFile(path, "w") as target:
        for info, content in members:
            if info.filename == "data":
                content = json.dumps(_without_addresses(json.loads(content)), indent=4).encode()
            fixed = zipfile.ZipInfo(info.filename, date_time=FIXED_TIME)
            fixed.compress_type, fixed.external_attr = info.compress_type, info.external_attr
            target.writestr(fixed, content)
