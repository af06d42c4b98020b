"""The student's exported files: their names, the writer and the reader.

- `student.pt`: the weights and the configuration (the validated `student` params, the indices of the
  proprio and command features the network reads, their count, the input layout and the privileged
  observation's size);
- `student_script.pt`: TorchScript, runnable without this package: raw history (B, H, P) -> actions (B, 12);
- `normalization.json`: the input normalization, the history length and the input layout.

The input layout (`StudentSpec.input_layout`) tells a user of the TorchScript file what to feed it: the
fields of one step's P inputs (names such as `proprio.joint_pos` or `command.yaw_rate`, sizes, in order) and
the history length H. The network's `StudentSpec` gives what the files say about the input (`features`,
`input_dim`, `history_steps`); the reader rebuilds the spec from them and refuses files that disagree.
"""

import json
import warnings
from pathlib import Path

import torch

from pipeline.env.observations import ObservationLayout
from pipeline.errors import MissingInputError, PipelineError
from pipeline.files import atomic_path, atomic_write_text
from pipeline.loading import load_or_name, read_json_object, require_keys
from pipeline.student.network import StudentNetwork
from pipeline.student.spec import StudentSpec
from pipeline.student.train import StudentDriver, StudentEnvPolicy

WEIGHTS_FILE = "student.pt"
SCRIPT_FILE = "student_script.pt"
NORMALIZATION_FILE = "normalization.json"
STUDENT_FILES = (WEIGHTS_FILE, SCRIPT_FILE, NORMALIZATION_FILE)
DROPPED_RECORDS = (".debug_pkl", ".data/serialization_id")
"""TorchScript records left out of the exported file (see `_without_debug_records`)."""
ADVICE = "rerun `quadrl student` (the stage that writes it)"


class StudentFileError(PipelineError, ValueError):
    """An exported student file that is empty, truncated or not what `export_student` writes."""


def _without_debug_records(path: Path) -> None:
    """Rewrite a TorchScript archive without its debug records: they hold the absolute path of the source
    files that were traced, so the same network saved from two clones would differ. The serialization id is a
    hash of the remaining records, written by torch's own archive writer (records stay aligned)."""
    reader = torch._C.PyTorchFileReader(str(path))
    records = {name: reader.get_record(name) for name in sorted(reader.get_all_records())
               if not name.endswith(DROPPED_RECORDS)}
    del reader
    clean = path.parent / "clean" / path.name  # the archive's folder name comes from the file name
    clean.parent.mkdir()
    writer = torch._C.PyTorchFileWriter(str(clean))
    for name, data in records.items():
        writer.write_record(name, data, len(data))
    writer.write_end_of_file()
    del writer
    clean.replace(path)
    clean.parent.rmdir()


def export_student(network: StudentNetwork, folder: Path, settings: dict) -> None:
    """Weights with their configuration (`settings`, the validated `student` params, then what `network.spec`
    and the network say about the input and the privileged size), and a TorchScript module that runs
    without this package."""
    spec = network.spec
    if settings.get("history_steps", spec.history_steps) != spec.history_steps:
        raise ValueError(f"the settings' history_steps {settings['history_steps']} are not the network's "
                         f"{spec.history_steps}")
    config = {**settings, "history_steps": spec.history_steps, "features": list(spec.indices),
              "input_dim": spec.input_dim, "input_layout": spec.input_layout(),
              "privileged_dim": network.aux_head.out_features}
    folder.mkdir(parents=True, exist_ok=True)
    with atomic_path(folder / WEIGHTS_FILE) as temporary:
        torch.save({"state_dict": network.state_dict(), "config": config}, temporary)
    with warnings.catch_warnings():  # the GRU's shape checks are traced as constants; the test checks batches
        warnings.simplefilter("ignore", torch.jit.TracerWarning)
        scripted = torch.jit.trace(network.eval(), torch.zeros(2, spec.history_steps, spec.input_dim))
    with atomic_path(folder / SCRIPT_FILE) as temporary:
        scripted.save(str(temporary))
        _without_debug_records(temporary)
    stats = {"mean": network.mean.tolist(), "std": network.std.tolist(), "history_steps": spec.history_steps,
             "input_layout": spec.input_layout()}
    atomic_write_text(folder / NORMALIZATION_FILE, json.dumps(stats) + "\n")


def _existing(model_dir: Path, name: str) -> Path:
    path = Path(model_dir) / name
    if not path.is_file():
        raise MissingInputError(f"{path}: student file missing (run `quadrl student` first)")
    return path


def _read_config(path: Path) -> dict:
    return torch.load(path, map_location="cpu", weights_only=True)["config"]


def load_spec(model_dir: Path, layout: ObservationLayout) -> StudentSpec:
    """The `StudentSpec` of the student exported to `model_dir`, read from `student.pt` in `layout`; refused
    when `student.pt` or `normalization.json` is damaged or disagrees with it."""
    weights, normalization = _existing(model_dir, WEIGHTS_FILE), _existing(model_dir, NORMALIZATION_FILE)
    config = load_or_name(weights, _read_config, StudentFileError, ADVICE)
    if not isinstance(config, dict):
        raise StudentFileError(f"{weights}: config is {type(config).__name__}, expected a dict; {ADVICE}")
    require_keys(config, ("features", "history_steps", "input_dim"), weights, StudentFileError, ADVICE)
    spec = StudentSpec.from_indices(config["features"], config["history_steps"], layout, weights)
    spec.check_file(weights, input_dim=config["input_dim"])
    stats = read_json_object(normalization, StudentFileError, ADVICE, required=("mean", "history_steps"))
    spec.check_file(normalization, history_steps=stats["history_steps"], input_dim=len(stats["mean"]))
    return spec


def load_student_policy(model_dir: Path, layout: ObservationLayout) -> StudentEnvPolicy:
    """The exported student (its TorchScript file, carrying the spec `load_spec` reads) as a policy of full
    observations laid out as `layout`."""
    for name in STUDENT_FILES:
        _existing(model_dir, name)
    network = load_or_name(Path(model_dir) / SCRIPT_FILE, lambda path: torch.jit.load(str(path), map_location="cpu"),
                           StudentFileError, ADVICE)
    network.spec = load_spec(model_dir, layout)
    return StudentDriver(network).policy()
