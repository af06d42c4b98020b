"""The package's floors import one way, nothing imports in a circle, and `dvc.yaml` lists exactly the files
each stage's code is built from (computed from the imports, so a new import cannot leave a stage stale)."""

import subprocess
import sys

import pytest
import yaml

from tests.import_graph import REPO_ROOT, cycles, imports_of, own_modules, stage_dependencies

LAYERS = (
    ("runs",),
    ("reporting", "viz"),
    ("student",),
    ("teacher",),
    ("evaluation",),
    ("env",),
    ("scene",),
    ("terrain",),
    ("machine",),
    ("seeds", "timing", "cluster"),
    ("params", "robot"),
    ("files", "hashing", "loading", "sources"),
    ("errors",),
)
"""Floors of `pipeline`, top to bottom (the README's layout section). A module may import its own package
and any package on a lower floor; packages on one floor are independent of each other."""
STAGES_MAY_IMPORT = ("pipeline.runs", "pipeline.params", "pipeline.errors", "stages")
"""`stages/` holds thin Typer commands: they reach the library only through its stage layer."""
FLOOR = {package: floor for floor, packages in enumerate(LAYERS) for package in packages}


def _package(module: str) -> str:
    return module.split(".")[1]


def test_every_pipeline_package_has_a_floor():
    packages = {_package(module) for module in own_modules() if module.startswith("pipeline.")}
    assert packages == set(FLOOR), f"packages without a floor: {packages - set(FLOOR)}; stale: {set(FLOOR) - packages}"


def test_pipeline_imports_only_downwards():
    upward = []
    for module in own_modules():
        if not module.startswith("pipeline."):
            continue
        for target in imports_of(module) - {"pipeline"}:  # the root package is an empty marker
            if not target.startswith("pipeline."):
                upward.append(f"{module} -> {target} (the library imports a stage command)")
            elif _package(target) != _package(module) and FLOOR[_package(target)] <= FLOOR[_package(module)]:
                upward.append(f"{module} -> {target}")
    assert not upward, "imports that go up or sideways:\n  " + "\n  ".join(sorted(upward))


def test_stage_commands_use_only_the_stage_layer():
    wrong = [f"{module} -> {target}" for module in own_modules() if module.startswith("stages.")
             for target in imports_of(module) if target not in ("pipeline", "stages") and not target.startswith(STAGES_MAY_IMPORT)]
    assert not wrong, "stage commands that reach past pipeline.runs:\n  " + "\n  ".join(sorted(wrong))


def test_no_import_cycles():
    assert cycles() == []


def _declared_code_deps(deps: list[str]) -> list[str]:
    files = set()
    for dep in deps:
        path = REPO_ROOT / dep
        if not dep.startswith(("pipeline", "stages", "assets")):
            continue
        files.update(p.relative_to(REPO_ROOT).as_posix() for p in path.rglob("*.py")) if path.is_dir() else files.add(dep)
    return sorted(files)


STAGES = yaml.safe_load((REPO_ROOT / "dvc.yaml").read_text())["stages"]


@pytest.mark.parametrize("stage", sorted(STAGES))
def test_dvc_yaml_lists_exactly_the_code_each_stage_imports(stage: str):
    command = STAGES[stage]["cmd"].split()[1]
    expected = stage_dependencies(f"stages.{command}")
    declared = _declared_code_deps(STAGES[stage]["deps"])
    missing, extra = sorted(set(expected) - set(declared)), sorted(set(declared) - set(expected))
    assert not missing and not extra, (
        f"dvc.yaml stage {stage!r}: missing deps {missing}, deps it never imports {extra}. "
        f"`python -m tests.import_graph` prints every stage's list."
    )


def test_params_load_without_the_simulation():
    """The bottom floor stays light: validating params imports neither the env nor gymnasium nor torch."""
    code = ("import sys, pipeline.params; loaded = [m for m in ('pipeline.env', 'gymnasium', 'torch', 'mujoco') "
            "if m in sys.modules]; print(loaded)")
    result = subprocess.run([sys.executable, "-c", code], cwd=REPO_ROOT, capture_output=True, text=True, check=True)
    assert result.stdout.strip() == "[]"
