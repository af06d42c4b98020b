"""`dvc.yaml`'s metrics and plots: the headline leads, every plot names its x and y, the ablation curves
are one overlay that matches params.yaml, and nothing plots a file no stage writes."""

import itertools
from pathlib import Path

import yaml

from pipeline.params import load_params
from pipeline.reporting.ablation import curve_file_name
from pipeline.teacher.variants import variant_name

REPO_ROOT = Path(__file__).resolve().parents[1]
DVC_YAML = yaml.safe_load((REPO_ROOT / "dvc.yaml").read_text())
PARAMS = load_params(REPO_ROOT / "params.yaml")
PLOTS = {name: spec for entry in DVC_YAML["plots"] for name, spec in entry.items()}


def _declared_outputs() -> list[str]:
    """Every output path of every stage (matrix stages with `${item.*}` expanded from params.yaml)."""
    items = [dict(zip(("schedule", "ent_coef", "seed"), combo)) for combo in
             itertools.product(PARAMS.ablate.schedules, PARAMS.ablate.ent_coefs, PARAMS.ablate.seeds)]
    paths = []
    for stage in DVC_YAML["stages"].values():
        for section in ("outs", "metrics", "plots"):
            for entry in stage.get(section, []):
                path = entry if isinstance(entry, str) else next(iter(entry))
                if "${item." in path:
                    for item in items:
                        expanded = path
                        for key, value in item.items():
                            expanded = expanded.replace(f"${{item.{key}}}", str(value))
                        paths.append(expanded)
                else:
                    paths.append(path)
    return paths


def _is_written_by_a_stage(path: str, outputs: list[str]) -> bool:
    return any(path == out or path.startswith(out.rstrip("/") + "/") for out in outputs)


def test_metrics_lead_with_the_headline_and_leave_out_the_full_evaluation_table():
    assert DVC_YAML["metrics"][0] == "reports/headline.json"
    assert "reports/metrics.json" not in DVC_YAML["metrics"]
    stage_metrics = [stage["metrics"] for stage in DVC_YAML["stages"].values() if "metrics" in stage]
    assert not stage_metrics, "stage-level metrics would be listed before the headline"
    outputs = _declared_outputs()
    for path in DVC_YAML["metrics"]:
        assert _is_written_by_a_stage(path, outputs), path


def test_every_plot_names_x_and_y_of_files_a_stage_writes():
    assert not [name for name, stage in DVC_YAML["stages"].items() if "plots" in stage], (
        "a stage-level plot without y plots the file's last column")
    outputs = _declared_outputs()
    for name, spec in PLOTS.items():
        assert isinstance(spec.get("x"), str) and isinstance(spec.get("y"), dict) and spec["y"], name
        for path in spec["y"]:
            assert _is_written_by_a_stage(path, outputs), f"plot {name}: {path} is no stage output"


def test_the_learning_rate_has_a_plot_of_its_own():
    for name, spec in PLOTS.items():
        fields = [field for value in spec["y"].values() for field in (value if isinstance(value, list) else [value])]
        if "learning_rate" in fields:
            assert set(fields) == {"learning_rate"}, f"plot {name} shares the learning rate's axis with {fields}"


def test_the_ablation_curves_are_one_overlay_of_every_cell():
    expected = {f"reports/ablation/curves/{curve_file_name(schedule, ent_coef)}"
                for schedule, ent_coef in itertools.product(PARAMS.ablate.schedules, PARAMS.ablate.ent_coefs)}
    assert set(PLOTS["ablation_return"]["y"]) == expected
    assert set(PLOTS["ablation_return"]["y"].values()) == {"mean_return"}
    adaptive = {f"data/ablate/{variant_name('adaptive', ent_coef, PARAMS.ablate.seeds[0])}/training.csv"
                for ent_coef in PARAMS.ablate.ent_coefs}
    assert set(PLOTS["ablation_learning_rate"]["y"]) == (adaptive if "adaptive" in PARAMS.ablate.schedules else set())
