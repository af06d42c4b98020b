"""The project's own import graph, read from the source (no code is run), for the architecture tests.

`python -m tests.import_graph` prints each DVC stage's code dependencies as `dvc.yaml` should list them;
`python -m tests.import_graph --write` rewrites them in `dvc.yaml` (data deps and comments stay as they are).
"""

import ast
import sys
from functools import cache
from pathlib import Path

REPO_ROOT = Path(__file__).resolve().parents[1]
OWN_PACKAGES = ("pipeline", "stages")
DATA_FILES = {"pipeline/robot.py": ("assets/go2.xml",)}
"""Files a module reads at run time, which a stage using the module depends on as well."""


def module_name(path: Path) -> str:
    parts = path.relative_to(REPO_ROOT).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def module_path(name: str) -> Path | None:
    """The source file of an own module or package, None for anything else."""
    base = REPO_ROOT.joinpath(*name.split("."))
    for candidate in (base.with_suffix(".py"), base / "__init__.py"):
        if candidate.is_file():
            return candidate
    return None


def own_modules() -> list[str]:
    return sorted(module_name(path) for package in OWN_PACKAGES for path in (REPO_ROOT / package).rglob("*.py"))


def _imported_names(path: Path) -> set[str]:
    """Every absolute module name an import statement of `path` names (also inside functions), with
    `from a.b import c` giving `a.b.c` when that is a module, else `a.b`."""
    tree = ast.parse(path.read_text(), filename=str(path))
    own = module_name(path)
    package = own if path.name == "__init__.py" else own.rpartition(".")[0]
    names: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                parts = package.split(".")
                base = ".".join(parts[: len(parts) - node.level + 1] + ([node.module] if node.module else []))
            else:
                base = node.module or ""
            names.add(base)
            names.update(f"{base}.{alias.name}" for alias in node.names if module_path(f"{base}.{alias.name}"))
    return {name for name in names if name.split(".")[0] in OWN_PACKAGES and module_path(name)}


@cache
def imports_of(name: str) -> frozenset[str]:
    """Own modules that module `name` imports directly, with the packages that importing them runs."""
    direct = _imported_names(module_path(name))
    with_packages = set(direct)
    for imported in direct:
        parts = imported.split(".")
        with_packages.update(".".join(parts[:i]) for i in range(1, len(parts)))
    with_packages.discard(name)
    return frozenset(with_packages)


def closure(name: str) -> set[str]:
    """`name` and every own module it imports, directly or not."""
    seen, todo = set(), [name]
    while todo:
        current = todo.pop()
        if current not in seen:
            seen.add(current)
            todo.extend(imports_of(current))
    return seen


def cycles() -> list[list[str]]:
    """Strongly connected groups of more than one module (Tarjan), each sorted."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    found: list[list[str]] = []
    sys.setrecursionlimit(10_000)

    def visit(node: str) -> None:
        index[node] = low[node] = len(index)
        stack.append(node)
        on_stack.add(node)
        ancestors = {".".join(node.split(".")[:i]) for i in range(1, node.count(".") + 1)}
        for target in imports_of(node) - ancestors:  # a module always runs its own package's __init__
            if target not in index:
                visit(target)
                low[node] = min(low[node], low[target])
            elif target in on_stack:
                low[node] = min(low[node], index[target])
        if low[node] == index[node]:
            group = []
            while True:
                member = stack.pop()
                on_stack.discard(member)
                group.append(member)
                if member == node:
                    break
            if len(group) > 1:
                found.append(sorted(group))

    for module in own_modules():
        if module not in index:
            visit(module)
    return found


def stage_dependencies(entry_module: str) -> list[str]:
    """The repository files (modules and the data they read) a stage whose command lives in `entry_module`
    depends on, as sorted paths relative to the repository root."""
    files = set()
    for module in closure(entry_module):
        relative = module_path(module).relative_to(REPO_ROOT).as_posix()
        if relative in ("pipeline/__init__.py", "stages/__init__.py") and module != entry_module:
            continue  # empty package markers
        files.add(relative)
        files.update(DATA_FILES.get(relative, ()))
    return sorted(files)


CODE_PREFIXES = ("pipeline", "stages", "assets")


def rewrite_dvc_deps(text: str, stages: dict) -> str:
    """`dvc.yaml`'s text with each stage's code deps replaced by `stage_dependencies` (its data deps first)."""
    lines, out, stage, i = text.splitlines(keepends=True), [], None, 0
    while i < len(lines):
        line = lines[i]
        if line.startswith("  ") and not line.startswith("   ") and line.rstrip().endswith(":"):
            stage = line.strip()[:-1]
        out.append(line)
        i += 1
        if line.rstrip() == "    deps:" and stage in stages:
            old = []
            while i < len(lines) and lines[i].startswith("      - "):
                old.append(lines[i][8:].strip())
                i += 1
            data = [dep for dep in old if not dep.startswith(CODE_PREFIXES)]
            code = stage_dependencies(f"stages.{stages[stage]['cmd'].split()[1]}")
            out.extend(f"      - {dep}\n" for dep in data + code)
    return "".join(out)


if __name__ == "__main__":
    import yaml

    dvc_yaml = REPO_ROOT / "dvc.yaml"
    definitions = yaml.safe_load(dvc_yaml.read_text())["stages"]
    if "--write" in sys.argv[1:]:
        dvc_yaml.write_text(rewrite_dvc_deps(dvc_yaml.read_text(), definitions))
    for name, definition in definitions.items():
        print(f"{name}:")
        for path in stage_dependencies(f"stages.{definition['cmd'].split()[1]}"):
            print(f"      - {path}")
