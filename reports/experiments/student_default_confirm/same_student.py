"""PREREGISTERED.md, check 1: is the rebuilt stage student (data/student) the experiment's student
(../student_selection_depth/student_seed0), weight for weight, with the same kept candidate?
Run from the repository root: python reports/experiments/student_default_confirm/same_student.py"""

import json
from pathlib import Path

import torch

HERE = Path(__file__).parent
REBUILT, EXPERIMENT = Path("data/student"), HERE.parent / "student_selection_depth" / "student_seed0"


def state(folder: Path) -> dict[str, torch.Tensor]:
    saved = torch.load(folder / "model" / "student.pt" if (folder / "model").is_dir() else folder / "student.pt",
                       map_location="cpu", weights_only=False)
    return saved["state_dict"] if "state_dict" in saved else saved


def main() -> None:
    rebuilt, experiment = state(REBUILT), state(EXPERIMENT)
    same_keys = rebuilt.keys() == experiment.keys()
    differing = [key for key in rebuilt if same_keys and not torch.equal(rebuilt[key], experiment[key])]
    kept = [json.loads(path.read_text())["finetune_kept_timesteps"]
            for path in (Path("reports/student/metrics.json"), EXPERIMENT / "metrics.json")]
    print(f"tensors: {len(rebuilt)} rebuilt, {len(experiment)} experiment; keys equal: {same_keys}; "
          f"differing tensors: {len(differing)} {differing[:5]}")
    print(f"kept candidate: rebuilt {kept[0]:,} steps, experiment {kept[1]:,} steps")
    print("verdict:", "bit-identical" if same_keys and not differing and kept[0] == kept[1] else "not identical")


if __name__ == "__main__":
    main()
