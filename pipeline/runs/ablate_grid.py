"""The `ablate` stage: every variant of the grid as a Ray task, skipping the finished ones.

The grid is `ablate.schedules` x `ablate.ent_coefs` x `ablate.seeds` (`variant_grid`). A variant's folder
`<out>/<variant>/` is finished when its config record (`config.json`, written last) equals the current one
and it holds its summary; such a variant is skipped. Every other variant is trained as a task reserving
`ablate.cpus_per_variant` cores, on a Ray instance started here or on the cluster at `address` /
`$RAY_ADDRESS`.

Placement never changes a result. A task gets the terrain files and the params from the driver (no shared
file system needed), runs with `ablate.cpus_per_variant` simulation threads (MuJoCo's batch is
bit-identical at any thread count) and one torch thread (more would change summation order, and the
result, with the core count of the node), trains into a scratch folder and sends the files back; the driver
writes them. Only the variant's timing file says where it ran (host, CPU, Ray node).

The driver writes `<out>/grid.json`, the index of the current grid. `<out>` holds exactly the grid's
variants, so its hash is a function of params and code: the folder and timing file of a variant that left
the grid move to `<checkpoints>/_out_of_grid/` (scratch, like the checkpoints), and move back, still
finished, when the variant returns to the grid.
"""

import json
import shutil
import tempfile
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from pipeline.cluster import connect, node_description, pack_folder, publish_folder, put, run_tasks, unpack_folder
from pipeline.files import atomic_write_text, ensure_writable
from pipeline.params import Params, validate_params
from pipeline.robot import ASSET_PATH
from pipeline.runs.ablate import run_variant
from pipeline.sources import source_fingerprint
from pipeline.teacher.variants import (
    CONFIG_FILE, GRID_FILE, SUMMARY_FILE, config_digest, variant_config, variant_grid, variant_name,
)
from pipeline.terrain.store import read_metadata

SET_ASIDE = "_out_of_grid"
"""In the checkpoint folder: results and timing files of variants that left the grid."""
VARIANT_CODE = "pipeline.runs.ablate"
"""The module whose imports make up a variant's code fingerprint."""


@dataclass(frozen=True)
class GridOutputs:
    out: Path
    """`<variant>/` folders (model, training.csv, metrics.json, config.json) and grid.json."""
    checkpoints: Path
    """`<variant>/` resumable checkpoints, on the node that trains it."""
    timing: Path
    """`<variant>.json`: wall times and where the variant ran."""


@dataclass(frozen=True)
class PlannedVariant:
    combo: tuple[str, float, int]
    name: str
    config: dict
    finished: bool


def read_config(folder: Path) -> dict | None:
    """A variant folder's config record, or None when it has none, an unreadable one, or no summary."""
    try:
        record = json.loads((folder / CONFIG_FILE).read_text())
    except (OSError, ValueError):
        return None
    return record if isinstance(record, dict) and (folder / SUMMARY_FILE).is_file() else None


def plan(params: Params, out: Path, terrain_files: dict, code: str) -> list[PlannedVariant]:
    """Every variant of the grid with its config record, and whether its folder already holds it finished."""
    planned = []
    for combo in variant_grid(params):
        name, config = variant_name(*combo), variant_config(params, *combo, terrain_files, code)
        planned.append(PlannedVariant(combo, name, config, read_config(Path(out) / name) == config))
    return planned


def run(params: Params, terrain_dir: Path, outputs: GridOutputs, address: str | None = None,
        log: Callable[[str], None] = print) -> dict:
    """Train every unfinished variant of the grid; write grid.json. Returns the names trained and skipped."""
    out = Path(outputs.out)
    terrain_files = read_metadata(terrain_dir)["files"]
    code = source_fingerprint(VARIANT_CODE, [ASSET_PATH])
    ensure_writable(folders=(out, outputs.checkpoints, outputs.timing))
    aside = set_aside(outputs, {variant_name(*combo) for combo in variant_grid(params)})
    if aside:
        log(f"ablate: {len(aside)} variant(s) no longer in the grid set aside in "
            f"{Path(outputs.checkpoints) / SET_ASIDE}: {', '.join(aside)}")
    planned = plan(params, out, terrain_files, code)
    todo = [variant for variant in planned if not variant.finished]
    skipped = [variant.name for variant in planned if variant.finished]
    if skipped:
        log(f"ablate: {len(skipped)} finished variant(s) with an unchanged configuration kept: {', '.join(skipped)}")
    if todo:
        cpus = params.ablate.cpus_per_variant
        with connect(address, params.ablate.local_cpus, cpus) as cluster:
            log(f"ablate: training {len(todo)} variant(s) on {cluster.describe()}, {cpus} CPU(s) each")
            terrain = put(pack_folder(Path(terrain_dir)))
            raw = params.model_dump(mode="json")
            arguments = [(raw, variant.combo, terrain, str(Path(outputs.checkpoints).resolve() / variant.name))
                         for variant in todo]
            for index, result in run_tasks(train_variant, arguments, cpus):
                variant = todo[index]
                _publish(out / variant.name, result["files"], variant.config)
                atomic_write_text(Path(outputs.timing) / f"{variant.name}.json",
                                  json.dumps({**result["timing"], **result["node"], "cpus": cpus}, indent=2) + "\n")
                summary = result["summary"]
                log(f"ablate {variant.name}: {summary['timesteps']} steps in "
                    f"{result['timing']['wall_time_s'] / 60:.1f} min on {result['node']['host']} "
                    f"(node {result['node']['ray_node_id'][:8]}), final return {summary['final_return']:.1f}")
    write_grid(out, planned)
    return {"trained": [variant.name for variant in todo], "skipped": skipped}


def set_aside(outputs: GridOutputs, grid: set[str]) -> list[str]:
    """Bring the set-aside folders and timing files of `grid`'s variants back, move those of every other
    folder in `outputs.out` to `<checkpoints>/_out_of_grid/`, and delete staging leftovers of a killed run
    (hidden entries). Returns the names set aside now."""
    out, timing, aside = Path(outputs.out), Path(outputs.timing), Path(outputs.checkpoints) / SET_ASIDE
    for name in sorted(grid):
        _move(aside / name, out / name)
        _move(aside / f"{name}.json", timing / f"{name}.json")
    moved = []
    for path in sorted(out.iterdir()):
        if path.name.startswith("."):
            shutil.rmtree(path, ignore_errors=True) if path.is_dir() else path.unlink(missing_ok=True)
        elif path.is_dir() and path.name not in grid:
            _move(path, aside / path.name)
            moved.append(path.name)
    for path in sorted(timing.glob("*.json")):
        if path.stem not in grid:
            _move(path, aside / path.name)
    return moved


def _move(source: Path, target: Path) -> None:
    if not source.exists():
        return
    if target.is_dir():
        shutil.rmtree(target)
    elif target.exists():
        target.unlink()
    target.parent.mkdir(parents=True, exist_ok=True)
    shutil.move(source, target)


def write_grid(out: Path, planned: list[PlannedVariant]) -> None:
    """`out/grid.json`: the current grid's variants with their config digests (no times, no hosts)."""
    index = {"variants": [{"variant": v.name, "schedule": v.combo[0], "ent_coef": v.combo[1], "seed": v.combo[2],
                           "config": config_digest(v.config)} for v in planned]}
    atomic_write_text(Path(out) / GRID_FILE, json.dumps(index, indent=2) + "\n")


def train_variant(raw_params: dict, combo: tuple[str, float, int], terrain: dict[str, bytes],
                  checkpoints: str) -> dict:
    """One Ray task: train and evaluate one variant in a scratch folder; return its files, summary, timing
    and the node it ran on."""
    import torch

    torch.set_num_threads(1)  # placement-independent results; the simulation threads use the task's share
    params = validate_params(raw_params, "the ablation's params")
    with tempfile.TemporaryDirectory(prefix="quadrl-ablate-") as scratch:
        terrain_dir, out, timing = Path(scratch) / "terrain", Path(scratch) / "out", Path(scratch) / "timing.json"
        unpack_folder(terrain, terrain_dir)
        summary = run_variant(params, *combo, terrain_dir, out, _checkpoint_folder(checkpoints, scratch), timing)
        summary.pop("timing")
        return {"files": pack_folder(out), "summary": summary, "timing": json.loads(timing.read_text()),
                "node": node_description()}


def _checkpoint_folder(path: str, scratch: str) -> Path:
    """The driver's checkpoint folder where this node can write it (the driver's machine, a shared file
    system), else one in the scratch folder (a remote node: a killed run starts over there)."""
    try:
        Path(path).mkdir(parents=True, exist_ok=True)
        return Path(path)
    except OSError:
        return Path(scratch) / "checkpoints"


def _publish(folder: Path, files: dict[str, bytes], config: dict) -> None:
    """The variant's folder: its files and its config record (the record is what marks it finished)."""
    record = (json.dumps(config, indent=2, sort_keys=True) + "\n").encode()
    publish_folder(folder, {**files, CONFIG_FILE: record})
