"""A seed sweep of the student (`quadrl student-sweep`, not a DVC stage): the `student` stage's work for
several `student.seed` values as Ray tasks, each into its own folder.

Every task gets the teacher, its rollouts and the terrains from the driver (no shared file system needed),
trains the student with `student.seed` replaced, reserves `student.train_threads` CPU cores, and sends its
outputs back: `<out>/seed<k>/` holds the model files, `training.csv`, `finetune.csv`, `metrics.json` (the
student-vs-teacher comparison per level) and `config.json`; the timing file with the host, CPU, Ray node and
the task's floating-point platform (`pipeline.machine`) goes to `<timing>/seed<k>.json`. A seed whose folder
holds the same config record (params, input file hashes, code fingerprint) is kept, not retrained.

The same seed trained on another CPU kind is another student (the last bits of the imitation differ, and the
fine-tuning turns them into another policy), and the config record does not hold the platform. So a sweep whose
seeds must be one recipe's can name a `platform` record (written by `quadrl platform`): each task compares its
machine's numeric platform with it before training and refuses, naming what differs.
"""

import hashlib
import json
import tempfile
from collections.abc import Callable
from pathlib import Path

from pipeline.cluster import connect, node_description, pack_folder, publish_folder, put, run_tasks, unpack_folder
from pipeline.errors import PipelineError
from pipeline.files import atomic_write_text, ensure_writable
from pipeline.machine import describe, numeric_part, platform_mismatch, read_description
from pipeline.params import Params, ParamsError, validate_params
from pipeline.robot import ASSET_PATH
from pipeline.runs.student import StudentOutputs
from pipeline.runs.student import run as run_student
from pipeline.sources import source_fingerprint

CONFIG_FILE = "config.json"
INPUTS = ("rollouts", "teacher", "terrain")


class PlatformMismatch(PipelineError):
    """A sweep task on a machine whose floating-point platform is not the one the sweep requires."""


def seed_params(params: Params, seed: int) -> Params:
    """`params` with `student.seed` = `seed`."""
    raw = params.model_dump(mode="json")
    raw["student"]["seed"] = seed
    return validate_params(raw, f"student seed {seed}")


def seed_config(params: Params, seed: int, inputs: dict[str, dict[str, bytes]], code: str) -> dict:
    """What one seed's student is computed from: the sections the student stage reads, its input files' hashes
    and the code fingerprint."""
    variant = seed_params(params, seed)
    return {
        "seed": seed,
        "params": {name: getattr(variant, name).model_dump(mode="json") for name in ("env", "teacher", "rollouts", "student")},
        "inputs": {name: {path: hashlib.sha256(content).hexdigest() for path, content in files.items()}
                   for name, files in inputs.items()},
        "code": code,
    }


def run(params: Params, seeds: list[int], inputs: dict[str, Path], out: Path, timing: Path,
        address: str | None = None, log: Callable[[str], None] = print,
        platform: Path | None = None) -> dict:
    """Train the student for every seed in `seeds` (keeping finished ones); `inputs` maps rollouts, teacher
    and terrain to their folders; with a `platform` record, a task on another platform fails before training."""
    if not seeds or len(set(seeds)) != len(seeds) or min(seeds) < 0:
        raise ParamsError(f"--seeds: expected distinct non-negative integers, got {seeds}")
    required_platform = read_description(platform) if platform is not None else None
    packed = {name: pack_folder(Path(inputs[name])) for name in INPUTS}
    code = source_fingerprint("pipeline.runs.student", [ASSET_PATH])
    ensure_writable(folders=(out, timing))
    configs = {seed: seed_config(params, seed, packed, code) for seed in seeds}
    todo = [seed for seed in seeds if _read_config(Path(out) / f"seed{seed}") != configs[seed]]
    kept = [seed for seed in seeds if seed not in todo]
    if kept:
        log(f"student-sweep: seeds {kept} finished with an unchanged configuration, kept")
    if todo:
        cpus = params.student.train_threads
        with connect(address, None, cpus, "student.train_threads") as cluster:
            log(f"student-sweep: training seeds {todo} on {cluster.describe()}, {cpus} CPU(s) each")
            shipped = put(packed)
            raw = params.model_dump(mode="json")
            tasks = [(raw, seed, shipped, required_platform) for seed in todo]
            for index, result in run_tasks(train_seed, tasks, cpus):
                seed = todo[index]
                record = (json.dumps(configs[seed], indent=2, sort_keys=True) + "\n").encode()
                publish_folder(Path(out) / f"seed{seed}", {**result["files"], CONFIG_FILE: record})
                atomic_write_text(Path(timing) / f"seed{seed}.json",
                                  json.dumps({**result["timing"], **result["node"], "cpus": cpus,
                                              "platform": result["platform"]}, indent=2) + "\n")
                log(f"student-sweep seed {seed}: {result['timing']['wall_time_s'] / 60:.1f} min on "
                    f"{result['node']['host']} (node {result['node']['ray_node_id'][:8]}, torch "
                    f"{result['platform']['torch_cpu_capability']})")
    return {"trained": todo, "kept": kept}


def _read_config(folder: Path) -> dict | None:
    try:
        record = json.loads((folder / CONFIG_FILE).read_text())
    except (OSError, ValueError):
        return None
    return record if isinstance(record, dict) and (folder / "metrics.json").is_file() else None


def task_platform(required: dict | None, seed: int) -> dict:
    """This machine's numeric platform; raises PlatformMismatch when it is not `required` (or when the two share
    no known part, so that they cannot be compared)."""
    platform = numeric_part(describe())
    if required is not None and (problem := platform_mismatch(required, platform)):
        raise PlatformMismatch(f"student seed {seed}: {problem}; nothing was trained")
    return platform


def train_seed(raw_params: dict, seed: int, inputs: dict[str, dict[str, bytes]],
               required_platform: dict | None = None) -> dict:
    """One Ray task: the student stage's work for one seed in a scratch folder (after checking the platform);
    returns its files, timing, node and platform."""
    platform = task_platform(required_platform, seed)
    params = seed_params(validate_params(raw_params, "the sweep's params"), seed)
    with tempfile.TemporaryDirectory(prefix="quadrl-student-") as scratch:
        root = Path(scratch)
        folders = {name: unpack_folder(inputs[name], root / "inputs" / name) for name in INPUTS}
        result = root / "out"
        outputs = StudentOutputs(result / "model", result / "training.csv", result / "metrics.json",
                                 result / "finetune.csv", root / "timing.json")
        run_student(params, folders["rollouts"], folders["teacher"], folders["terrain"], outputs)
        return {"files": pack_folder(result), "timing": json.loads(outputs.timing.read_text()),
                "node": node_description(), "platform": platform}
