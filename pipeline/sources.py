"""The fingerprint of the code a piece of work runs: its module and every `pipeline` module it imports.

A finished ablation variant is kept only while this fingerprint (and its params) are unchanged, so an edit
to any file its training imports retrains it, and an edit elsewhere (the report, another stage) does not.
The walk reads the import statements (the same way `tests/import_graph.py` derives `dvc.yaml`'s code deps),
including imports inside functions; a module's name, not its path, enters the hash, so two checkouts of
the same code in different folders agree.
"""

import ast
import hashlib
import importlib.util
from collections.abc import Iterable
from pathlib import Path

PACKAGE = "pipeline"


def imported_modules(root: str) -> dict[str, Path]:
    """`root` and every `pipeline` module it imports, directly or not: module name -> source file."""
    found: dict[str, Path] = {}
    todo = [root]
    while todo:
        name = todo.pop()
        if name in found:
            continue
        try:
            spec = importlib.util.find_spec(name)
        except (ImportError, ValueError):  # `from pipeline.x import name` names an attribute, not a module
            spec = None
        if spec is None or not spec.origin or not spec.origin.endswith(".py"):
            continue
        path = Path(spec.origin)
        found[name] = path
        package = name if path.name == "__init__.py" else name.rpartition(".")[0]
        for node in ast.walk(ast.parse(path.read_text(), str(path))):
            if isinstance(node, ast.Import):
                targets = [alias.name for alias in node.names]
            elif isinstance(node, ast.ImportFrom):
                base = node.module or ""
                if node.level:
                    parent = package.rsplit(".", node.level - 1)[0] if node.level > 1 else package
                    base = f"{parent}.{base}" if base else parent
                targets = [base] + [f"{base}.{alias.name}" for alias in node.names]
            else:
                continue
            for target in targets:
                parts = target.split(".")
                if parts[0] == PACKAGE:
                    todo += [".".join(parts[:k]) for k in range(1, len(parts) + 1)]
    return found


def source_fingerprint(root: str, extra_files: Iterable[Path] = ()) -> str:
    """SHA-256 (hex) of the sources `imported_modules(root)` finds, by module name, and of `extra_files`
    (by file name: data the code reads, such as the robot's MJCF)."""
    digest = hashlib.sha256()
    parts = [(name, path) for name, path in imported_modules(root).items()]
    parts += [(f"file:{Path(path).name}", Path(path)) for path in extra_files]
    for name, path in sorted(parts):
        content = path.read_bytes()
        digest.update(f"{name}\0{len(content)}\0".encode())
        digest.update(content)
    return digest.hexdigest()
