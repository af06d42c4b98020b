"""The report: tables, claim verdicts, ablation aggregation, and a README rendered from tiny stage outputs."""

import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from pipeline.params import LEVEL_NAMES, validate_params
from pipeline.reporting.ablation import AblationError, load_runs, summarize_runs
from pipeline.reporting.inputs import ReportInputError
from pipeline.runs.report import ReportInputs, ReportOutputs
from pipeline.runs.report import run as build_report
from pipeline.reporting.tables import markdown_table
from pipeline.teacher.variants import smoothed, summarize_training, variant_name, variant_params

FEET = [0.4, 0.4, 0.5, 0.4]


def level_result(distance: float, fall_rate: float) -> dict:
    return {"episodes": 4, "success_rate": 1 - fall_rate, "fall_rate": fall_rate, "forward_velocity": distance / 20,
            "distance": distance, "cost_of_transport": 1.5, "contact_fraction": FEET, "mean_squared_torque": 100.0,
            "reward_terms": {"forward_velocity": 0.1, "alive": 0.25}, "value_l2_error": 0.1,
            "value_explained_variance": 0.8, "mean_observed_return": 5.0, "episode_length": 1000.0}


def evaluation(student_distance: float = 19.0, student_falls: float = 0.0) -> dict:
    return {"teacher": {level: level_result(20.0, 0.0) for level in LEVEL_NAMES},
            "student": {level: level_result(student_distance, student_falls) for level in LEVEL_NAMES}}


def write_episodes(path: Path, results: dict) -> None:
    """An `episodes.csv` whose episodes all have the level's mean distance, and its falls first."""
    rows = []
    for policy, levels in results.items():
        for level, m in levels.items():
            falls = round(m["fall_rate"] * m["episodes"])
            rows += [{"policy": policy, "level": level, "episode": i, "distance": m["distance"], "fell": i < falls}
                     for i in range(m["episodes"])]
    pd.DataFrame(rows).to_csv(path, index=False)


def training_rows(scale: float, n: int = 12) -> list[dict]:
    return [{"iteration": i + 1, "timesteps": 64 * (i + 1), "wall_time": i, "mean_return": scale * i, "fall_rate": 0.5,
             "forward_velocity": 0.1 * i, "value_loss": 0.01, "learning_rate": 3e-4,
             **{f"level_{name}": 0.25 for name in LEVEL_NAMES}} for i in range(n)]


def write_variant(folder: Path, schedule: str, ent_coef: float, seed: int, scale: float, success: float,
                  perturbed_success: float | None = None) -> None:
    """A variant's folder as `quadrl ablate` writes it; without `perturbed_success`, as an older ablate wrote
    it (no evaluation under perturbation)."""
    name = variant_name(schedule, ent_coef, seed)
    (folder / name).mkdir(parents=True, exist_ok=True)
    rows = training_rows(scale)
    pd.DataFrame(rows).to_csv(folder / name / "training.csv", index=False)
    summary = {"variant": name, "schedule": schedule, "ent_coef": ent_coef, "seed": seed, "timesteps": 768,
               **summarize_training(rows), "hardest_level_success": success,
               "mean_success": success, "levels": {level: level_result(10.0 * success, 1 - success)
                                                   for level in LEVEL_NAMES}}
    if perturbed_success is not None:
        perturbed = {level: level_result(10.0 * perturbed_success, 1 - perturbed_success)
                     for level in ("steep_slopes", "hills_rough")}
        summary.update(pushes_success=perturbed_success, low_friction_success=perturbed_success - 0.05,
                       perturbed={"pushes": perturbed, "low_friction": perturbed})
    (folder / name / "metrics.json").write_text(json.dumps(summary))


def write_grid(folder: Path, perturbed_effect: float | None) -> None:
    """The 2 x 2 x 2 grid of the fixture: entropy adds 0.5 to the success, and `perturbed_effect` to the
    success under perturbation (None: summaries without it)."""
    for schedule, scale in (("fixed", 1.0), ("adaptive", 2.0)):
        for ent_coef, success in ((0.0, 0.25), (0.01, 0.75)):
            for seed in (0, 1):
                perturbed = None if perturbed_effect is None else 0.3 + perturbed_effect * (ent_coef > 0) + 0.01 * seed
                write_variant(folder, schedule, ent_coef, seed, scale + 0.01 * seed, success + 0.01 * seed, perturbed)


@pytest.fixture
def stage_outputs(tmp_path: Path) -> tuple[ReportInputs, ReportOutputs]:
    reports = tmp_path / "reports"
    for folder in ("terrain", "teacher", "student", "evaluation"):
        (reports / folder).mkdir(parents=True)
    import matplotlib.pyplot as plt

    plt.imsave(reports / "terrain" / "flat.png", np.zeros((4, 4)))
    pd.DataFrame(training_rows(1.0)).to_csv(reports / "teacher" / "training.csv", index=False)
    (reports / "teacher" / "metrics.json").write_text(json.dumps(
        {"timesteps": 768, "resumed_from": None, "levels": {lvl: level_result(20, 0) for lvl in LEVEL_NAMES}}))
    pd.DataFrame({"phase": ["bc", "bc", "dagger_1"], "epoch": [1, 2, 3], "train_action_mse": [0.3, 0.2, 0.1],
                  "validation_action_mse": [0.3, 0.25, 0.2]}).to_csv(reports / "student" / "training.csv", index=False)
    pd.DataFrame({"iteration": [1, 2], "timesteps": [32, 64], "episodes": [0, 3], "fall_rate": [np.nan, 0.5],
                  "distance": [np.nan, 4.0]}).to_csv(reports / "student" / "finetune.csv", index=False)
    (reports / "student" / "metrics.json").write_text(json.dumps(
        {"dagger_rounds": 1, "imu": True, "samples": 100, "finetune_timesteps": 64,
         "finetune_kept_timesteps": 32, "finetune_candidates": [{"timesteps": 0, "score": 0.5}, {"timesteps": 32, "score": 0.7},
                                                                 {"timesteps": 64, "score": 0.6}]}))
    (reports / "metrics.json").write_text(json.dumps(evaluation()))
    write_episodes(reports / "evaluation" / "episodes.csv", evaluation())
    (reports / "evaluation" / "run.json").write_text(json.dumps(
        {"episodes": 4, "seed": 1, "recordings": ["teacher_flat.rrd", "teacher_vs_student_hills_rough.rrd"]}))
    (reports / "timing" / "ablate").mkdir(parents=True)
    (reports / "timing" / "teacher.json").write_text(json.dumps({"wall_time_s": 70.0, "training_wall_time_s": 60.0}))
    (reports / "timing" / "evaluate.json").write_text(json.dumps(
        {"wall_time_s": 5.0, "recording_bytes": {"teacher_flat.rrd": 1_500_000}}))
    (reports / "timing" / "ablate" / "fixed-ent0.0-seed0.json").write_text(json.dumps({"wall_time_s": 600.0}))
    rollouts = tmp_path / "rollouts"
    rollouts.mkdir()
    (rollouts / "manifest.json").write_text(json.dumps({"samples": 96}))
    ablation = tmp_path / "ablate"
    write_grid(ablation, perturbed_effect=0.4)
    inputs = ReportInputs(reports / "terrain", reports / "teacher" / "training.csv",
                          reports / "teacher" / "metrics.json", rollouts / "manifest.json",
                          reports / "student" / "training.csv", reports / "student" / "metrics.json",
                          reports / "student" / "finetune.csv", reports / "metrics.json", reports / "evaluation" / "run.json",
                          reports / "evaluation" / "episodes.csv", ablation,
                          reports / "timing")
    return inputs, ReportOutputs(reports / "README.md", reports / "figures", reports / "ablation",
                                 reports / "timing" / "summary.md", reports / "headline.json")


def test_report_names_the_teachers_robots_mirror_loss_and_training_levels(stage_outputs):
    inputs, outputs = stage_outputs
    plain = build_report(validate_params({}), inputs, outputs).read_text()
    assert "steps, 64 robots, schedule" in plain and "mirror" not in plain and "train_levels" not in plain
    recipe = validate_params({"teacher": {"num_envs": 256, "ppo": {"mirror_weight": 1.0}},
                              "terrain": {"train_levels": {"steep_slopes": {"slope_deg_min": 9, "slope_deg_max": 18}}}})
    readme = build_report(recipe, inputs, outputs).read_text()
    assert "steps, 256 robots, schedule" in readme and "mirror-symmetry loss weight 1, seed 0" in readme
    assert "- Training terrains (teacher, rollouts, student): their own steep_slopes 9-18 degrees" in readme


def test_report_names_the_students_finetuning_recipe(stage_outputs):
    inputs, outputs = stage_outputs
    plain = build_report(validate_params({}), inputs, outputs).read_text()
    assert ("64 steps (64 robots, rate 0.0003, exploration log std -1 at the start, the teacher's reward) "
            "(`reports/student/finetune.csv`)") in plain
    recipe = validate_params({"student": {"finetune": {"num_envs": 256, "schedule": "linear", "log_std": -1.4,
                                                       "reward_weights": {"foot_clearance": 5.0}}}})
    readme = build_report(recipe, inputs, outputs).read_text()
    assert ("(256 robots, rate 0.0003 decaying linearly to 0, exploration log std -1.4 at the start, the teacher's "
            "reward with foot_clearance 5)") in readme


def test_report_warns_when_the_ablation_was_trained_from_other_settings(stage_outputs):
    inputs, outputs = stage_outputs
    params = validate_params({})
    variant = variant_params(params, "fixed", 0.0, 0)
    record = {"params": {"env": variant.env.model_dump(mode="json"), "teacher": variant.teacher.model_dump(mode="json")}}
    (inputs.ablation / variant_name("fixed", 0.0, 0) / "config.json").write_text(json.dumps(record))
    assert "out of date" not in build_report(params, inputs, outputs).read_text()
    changed = validate_params({"teacher": {"ppo": {"mirror_weight": 1.0}}, "env": {"num_threads": 1}})
    readme = build_report(changed, inputs, outputs).read_text()
    assert "## The ablation is out of date" in readme
    assert "**1 of 8 ablation runs were trained from other settings" in readme
    assert "`teacher.ppo.mirror_weight`" in readme
    assert "env.num_threads" not in readme  # a variant's threads are the ablation's own (cpus_per_variant)


def test_report_renders_tables_figures_and_verdicts(stage_outputs):
    inputs, outputs = stage_outputs
    readme = build_report(validate_params({}), inputs, outputs).read_text()
    for heading in ("## What was run", "## Terrains", "## Teacher training", "## Teacher and student per level",
                    "## Student training", "## Ablation", "## The seed document's claims", "## Recordings"):
        assert heading in readme, heading
    # adaptive runs return twice as much; their spread and hardest-level distance equal the fixed runs'
    assert "| peak training return (IQM) | adaptive > fixed |" in readme
    assert "especially on the hardest level: **not resolved**" in readme
    assert "gives more robust gaits (success: no fall and at least 5 m forward): **holds**" in readme
    assert "before success needed a distance" in readme  # these summaries have no success distance
    assert "| success under pushes (up to 1 m/s every 4 s) (IQM) | c2>0 > c2=0 |" in readme
    assert "| success on ground of friction 0.3 (IQM) | c2>0 > c2=0 |" in readme
    assert "the mean success over steep_slopes and hills_rough, with pushes of up to 1 m/s every 4 s" in readme
    assert "| success (pushes) | success (low friction) |" in readme
    assert "baseline (fixed rate, c2 = 0): **not resolved**" in readme and "rerun the ablation" in readme
    assert "distance at least 0.90 of it, over the levels): **holds**" in readme
    assert "| distance per evaluation episode (m) (ratio) | student / teacher > 0.9 |" in readme
    assert "flat 0.95 [0.95, 0.95]" in readme  # every episode at the level's mean: a point interval
    assert "## The adaptive learning rate" in readme and "Final learning rates: adaptive-ent0.0-seed0 0.0003" in readme
    # the default cell is the default teacher's (adaptive, c2 0.01): success 0.75 and 0.76, so 7.5 and 7.6 m
    assert "seed 0 7.5 m, seed 1 7.6 m. **0 of 2 seeds walk the 15 m**" in readme
    assert "kept the candidate after 32 steps, the best of 3" in readme
    assert "| 0 % (0–49) |" in readme  # no fall in 4 episodes: the 95 % Wilson interval reaches 49 %
    assert "one fall is 25 points" in readme
    assert "following the robot: `teacher_flat.rrd`." in readme and "plot: `teacher_vs_student_hills_rough.rrd`." in readme
    assert "![flat](terrain/flat.png)" in readme
    for figure in ("teacher_training", "student_training", "teacher_vs_student", "ablation_curves", "ablation_bars",
                   "adaptive_rate"):
        path = outputs.figures / f"{figure}.png"
        assert path.stat().st_size > 1000 and f"figures/{figure}.png" in readme
    summary = pd.read_csv(outputs.ablation_tables / "summary.csv")
    assert len(summary) == 4 and set(summary.seeds) == {2}
    headline = json.loads(outputs.headline.read_text())
    assert headline["claims"] == {"adaptive_lr": "not resolved", "entropy": "holds", "value_error": "not resolved",
                                  "student_near_teacher": "holds"}
    assert headline["episodes"] == 4 and list(headline)[2:] == list(LEVEL_NAMES)
    assert headline["flat"] == {"distance_ratio": 0.95, "fall_rate_gap": 0.0, "teacher_distance": 20.0,
                                "student_distance": 19.0, "teacher_fall_rate": 0.0, "student_fall_rate": 0.0}
    assert len(list((outputs.ablation_tables / "curves").glob("*.csv"))) == 4


def test_success_under_perturbation_decides_the_entropy_claim(stage_outputs):
    inputs, outputs = stage_outputs
    write_grid(inputs.ablation, perturbed_effect=-0.2)  # entropy helps unperturbed, hurts under perturbation
    readme = build_report(validate_params({}), inputs, outputs).read_text()
    assert "gives more robust gaits (success: no fall and at least 5 m forward): **contradicted**" in readme
    assert json.loads(outputs.headline.read_text())["claims"]["entropy"] == "contradicted"
    runs = pd.read_csv(outputs.ablation_tables / "runs.csv")
    assert runs.loc[runs.ent_coef > 0, "pushes_success"].max() < runs.loc[runs.ent_coef == 0, "pushes_success"].min()
    summary = pd.read_csv(outputs.ablation_tables / "summary.csv").set_index(["schedule", "ent_coef"])
    assert summary.loc[("fixed", 0.01), "low_friction_success_mean"] == pytest.approx(0.1 + 0.005 - 0.05)


def test_summaries_of_an_older_ablate_skip_the_perturbed_comparisons(stage_outputs):
    inputs, outputs = stage_outputs
    write_grid(inputs.ablation, perturbed_effect=None)
    readme = build_report(validate_params({}), inputs, outputs).read_text()
    assert "gives more robust gaits (success: no fall and at least 5 m forward): **holds**" in readme
    assert "success under pushes" not in readme and "success on ground of friction" not in readme
    assert "no evaluation under perturbation (written by an older `quadrl ablate`)" in readme
    assert "comparisons under pushes and low friction are skipped (rerun the ablation)" in readme
    assert pd.read_csv(outputs.ablation_tables / "runs.csv").pushes_success.isna().all()


def test_report_without_finetuning_draws_only_the_imitation_panel(stage_outputs):
    import matplotlib.image

    inputs, outputs = stage_outputs
    build_report(validate_params({}), inputs, outputs)
    with_finetune = matplotlib.image.imread(outputs.figures / "student_training.png").shape
    inputs.student_finetune_log.write_text("")  # what the student stage writes at finetune.timesteps 0
    build_report(validate_params({}), inputs, outputs)
    without = matplotlib.image.imread(outputs.figures / "student_training.png").shape
    assert without[1] < with_finetune[1] and without[0] == with_finetune[0]


def test_report_names_a_missing_input(stage_outputs):
    inputs, outputs = stage_outputs
    inputs.evaluation_metrics.unlink()
    with pytest.raises(ReportInputError, match=r"metrics.json: missing"):
        build_report(validate_params({}), inputs, outputs)
    assert not outputs.readme.exists()


def test_load_runs_names_an_unfinished_variant(stage_outputs):
    inputs, _ = stage_outputs
    (inputs.ablation / "fixed-ent0.0-seed0" / "metrics.json").unlink()
    with pytest.raises(AblationError, match=r"fixed-ent0.0-seed0/metrics.json: missing"):
        load_runs(inputs.ablation)


def test_load_runs_keeps_the_expected_variants_and_names_a_missing_one(stage_outputs):
    inputs, _ = stage_outputs
    write_variant(inputs.ablation, "linear", 0.0, 7, 1.0, 0.5)  # left over from a larger matrix
    expected = [(s, c, seed) for s in ("fixed", "adaptive") for c in (0.0, 0.01) for seed in (0, 1)]
    runs = load_runs(inputs.ablation, expected)
    assert len(runs) == 8 and "linear" not in set(runs.schedule)
    with pytest.raises(AblationError, match=r"no finished variant for .*\('fixed', 0.0, 2\)"):
        load_runs(inputs.ablation, expected + [("fixed", 0.0, 2)])


def test_load_runs_names_a_corrupt_summary(stage_outputs):
    inputs, _ = stage_outputs
    (inputs.ablation / "adaptive-ent0.01-seed1" / "metrics.json").write_text("{not json")
    with pytest.raises(AblationError, match=r"adaptive-ent0.01-seed1/metrics.json: not valid JSON"):
        load_runs(inputs.ablation)


def test_report_names_a_missing_metric(stage_outputs):
    inputs, outputs = stage_outputs
    broken = evaluation()
    del broken["student"]["steep_slopes"]["fall_rate"]
    inputs.evaluation_metrics.write_text(json.dumps(broken))
    with pytest.raises(ReportInputError, match=r"student.steep_slopes lacks \['fall_rate'\]"):
        build_report(validate_params({}), inputs, outputs)


def test_summarize_runs_gives_mean_and_spread_over_seeds(stage_outputs):
    inputs, _ = stage_outputs
    summary = summarize_runs(load_runs(inputs.ablation)).set_index(["schedule", "ent_coef"])
    row = summary.loc[("fixed", 0.0)]
    assert row.seeds == 2
    assert row.mean_success_mean == pytest.approx(0.255)
    assert row.mean_success_min == pytest.approx(0.25) and row.mean_success_max == pytest.approx(0.26)


def test_report_claims_are_the_same_bytes_under_the_bootstrap_seed(stage_outputs):
    inputs, outputs = stage_outputs
    first = build_report(validate_params({}), inputs, outputs).read_text()
    assert build_report(validate_params({}), inputs, outputs).read_text() == first
    other = build_report(validate_params({"ablate": {"bootstrap_seed": 1}}), inputs, outputs).read_text()
    assert other != first and "seed `ablate.bootstrap_seed` = 1" in other


def test_markdown_table_checks_its_shape():
    assert markdown_table(["a", "b"], [["x", 1.234]]) == "| a | b |\n|:---|---:|\n| x | 1.23 |\n"
    with pytest.raises(ValueError, match="2 cells for 3 columns"):
        markdown_table(["a", "b", "c"], [["x", 1]])


def test_variant_params_replace_schedule_entropy_seed_and_budget():
    params = validate_params({"ablate": {"total_timesteps": 1234}})
    variant = variant_params(params, "adaptive", 0.0, 5)
    assert variant.teacher.ppo.schedule == "adaptive" and variant.teacher.ppo.ent_coef == 0.0
    assert variant.teacher.seed == 5 and variant.teacher.total_timesteps == 1234
    assert variant.teacher.ppo.learning_rate == 3e-4  # ablate.learning_rate: both schedules start there
    fixed = variant_params(validate_params({"teacher": {"ppo": {"learning_rate": 1e-3}}}), "fixed", 0.0, 5)
    assert fixed.teacher.ppo.learning_rate == 3e-4


def test_variant_params_keep_the_ablations_robot_count_whatever_the_teacher_trains_with():
    params = validate_params({"teacher": {"num_envs": 256}})
    assert variant_params(params, "fixed", 0.0, 0).teacher.num_envs == 64  # ablate.num_envs default
    assert params.teacher.num_envs == 256  # the teacher's own count is left as it was
    teachers = validate_params({"teacher": {"num_envs": 256}, "ablate": {"num_envs": None}})
    assert variant_params(teachers, "fixed", 0.0, 0).teacher.num_envs == 256
    with pytest.raises(ValueError, match="ablate.num_envs"):
        validate_params({"ablate": {"num_envs": 0}})


def test_variant_params_lay_the_ablation_reward_weights_over_the_teachers():
    params = validate_params({"env": {"reward": {"weights": {"forward_velocity": 0.4, "alive": 0.25}}},
                              "ablate": {"reward_weights": {"forward_velocity": 1.0}}})
    variant = variant_params(params, "fixed", 0.01, 0)
    assert variant.env.reward.weights == {"forward_velocity": 1.0, "alive": 0.25}
    assert variant.env.reward.resolved_weights()["forward_velocity"] == 1.0
    assert params.env.reward.weights["forward_velocity"] == 0.4  # the teacher's reward is left as it was
    unchanged = variant_params(validate_params({"env": {"reward": {"weights": {"alive": 0.25}}}}), "fixed", 0.0, 0)
    assert unchanged.env.reward.weights == {"alive": 0.25}


def test_ablate_reward_weights_reject_unknown_terms_and_negative_weights():
    with pytest.raises(ValueError, match=r"ablate.reward_weights names unknown reward term\(s\) \['speed'\]"):
        validate_params({"ablate": {"reward_weights": {"speed": 1.0}}})
    with pytest.raises(ValueError, match="ablate.reward_weights must be >= 0.*forward_velocity"):
        validate_params({"ablate": {"reward_weights": {"forward_velocity": -1.0}}})


def test_variant_params_reject_an_unknown_schedule():
    with pytest.raises(ValueError, match="teacher.ppo.schedule"):
        variant_params(validate_params({}), "cosine", 0.0, 0)


def test_smoothed_is_a_trailing_mean():
    np.testing.assert_allclose(smoothed(np.array([1.0, 3.0, 5.0, 7.0]), window=2), [1.0, 2.0, 4.0, 6.0])


def test_smoothed_skips_iterations_without_finished_episodes():
    """Early iterations log NaN (no episode ended yet): they must not make every later mean NaN."""
    values = np.array([np.nan, np.nan, 2.0, 4.0, np.nan, 8.0])
    np.testing.assert_allclose(smoothed(values, window=2), [np.nan, np.nan, 2.0, 3.0, 4.0, 8.0])
    rows = [{"mean_return": r, "value_loss": 1.0, "learning_rate": 1e-3, "fall_rate": 0.0} for r in values]
    summary = summarize_training(rows)
    assert summary["peak_return"] == pytest.approx(14 / 3) and summary["final_return"] == pytest.approx(14 / 3)


def test_ablate_params_reject_duplicates_and_empty_lists():
    with pytest.raises(ValueError, match="seeds lists a value twice"):
        validate_params({"ablate": {"seeds": [0, 0]}})
    with pytest.raises(ValueError, match="schedules must list at least one value"):
        validate_params({"ablate": {"schedules": []}})


def test_wilson_interval_known_values_and_bad_counts():
    from pipeline.reporting.stats import rate_with_interval, wilson_interval

    low, high = wilson_interval(8, 16)
    assert (round(low, 3), round(high, 3)) == (0.28, 0.72)
    assert wilson_interval(0, 16)[0] == 0.0 and round(wilson_interval(0, 16)[1], 3) == 0.194
    assert wilson_interval(16, 16)[1] == 1.0 and round(wilson_interval(16, 16)[0], 3) == 0.806
    assert rate_with_interval(0.375, 16) == "38 % (18–61)"
    with pytest.raises(ValueError, match="trials must be positive"):
        wilson_interval(0, 0)
    with pytest.raises(ValueError, match=r"events must lie in \[0, 4\], got 5"):
        wilson_interval(5, 4)


def test_headline_metrics_per_level_and_verdicts():
    from pipeline.reporting.headline import headline_metrics

    results = evaluation(student_distance=15.0, student_falls=0.25)
    results["teacher"]["hills_rough"] = level_result(0.0, 1 / 64)
    headline = headline_metrics(results, {"student_near_teacher": "does not hold"})
    assert headline["claims"] == {"student_near_teacher": "does not hold"}
    assert headline["flat"]["distance_ratio"] == 0.75 and headline["flat"]["fall_rate_gap"] == 0.25
    assert headline["hills_rough"]["distance_ratio"] is None  # the teacher did not move
    assert headline["hills_rough"]["teacher_fall_rate"] == 0.0156 and headline["hills_rough"]["fall_rate_gap"] == 0.2344


def test_report_names_a_short_or_damaged_episodes_table(stage_outputs):
    inputs, outputs = stage_outputs
    table = pd.read_csv(inputs.evaluation_episodes)
    table.iloc[1:].to_csv(inputs.evaluation_episodes, index=False)  # one teacher episode on flat lost
    with pytest.raises(ReportInputError, match=r"episodes.csv: teacher on flat has 3 episodes, the metrics count 4"):
        build_report(validate_params({}), inputs, outputs)
    table.assign(distance=["far"] + [1.0] * (len(table) - 1)).to_csv(inputs.evaluation_episodes, index=False)
    with pytest.raises(ReportInputError, match="column distance holds non-numeric or non-finite values"):
        build_report(validate_params({}), inputs, outputs)
    table.drop(columns="fell").to_csv(inputs.evaluation_episodes, index=False)
    with pytest.raises(ReportInputError, match=r"missing columns \['fell'\]"):
        build_report(validate_params({}), inputs, outputs)
    inputs.evaluation_episodes.unlink()
    with pytest.raises(ReportInputError, match="episodes.csv: missing"):
        build_report(validate_params({}), inputs, outputs)
    assert not outputs.readme.exists()  # nothing written on bad input


def test_the_budget_section_counts_the_seeds_that_walk_in_the_default_cell_and_every_cell():
    from pipeline.reporting.readme import _budget_section

    params = validate_params({"teacher": {"ppo": {"schedule": "fixed", "ent_coef": 0.01}}})
    runs = pd.DataFrame({"schedule": ["fixed", "fixed", "fixed", "adaptive"], "ent_coef": [0.01, 0.01, 0.0, 0.01],
                         "seed": [1, 0, 0, 0], "flat_distance": [10.0, 19.6, 30.0, 30.0]})
    text = _budget_section(params, runs)
    assert "seed 0 19.6 m, seed 1 10.0 m. **1 of 2 seeds walk the 15 m**" in text and "mean over seeds 14.8 m" in text
    assert "- fixed, c2 = 0: 1 of 1 seeds walk 15 m (mean 30.0 m, lowest 30.0 m)" in text
    assert "- fixed, c2 = 0.01: 1 of 2 seeds walk 15 m (mean 14.8 m, lowest 10.0 m)" in text
    without = _budget_section(params, runs[runs.schedule == "adaptive"])
    assert "no run of the default cell (fixed, c2 = 0.01, the teacher's)" in without
    assert "- adaptive, c2 = 0.01: 1 of 1 seeds walk 15 m (mean 30.0 m" in without and "- fixed" not in without
    assert "ablate.reward_weights" not in text  # the ablation's reward is the teacher's


def test_the_report_names_the_ablation_reward_weights_that_differ_from_the_teachers():
    from pipeline.reporting.readme import _reward_change

    params = validate_params({"env": {"reward": {"weights": {"forward_velocity": 0.4}}},
                              "ablate": {"reward_weights": {"forward_velocity": 1.0, "alive": 0.0}}})
    assert _reward_change(params) == (", with the reward weight forward_velocity 1 instead of the teacher's 0.4 "
                                      "(`ablate.reward_weights`)")  # alive is 0 in both: not a change
    two = validate_params({"ablate": {"reward_weights": {"forward_velocity": 1.0, "alive": 0.5}}})
    assert _reward_change(two).startswith(", with the reward weights forward_velocity 1 instead of the teacher's 0.4, "
                                          "alive 0.5 instead of the teacher's 0")
    assert _reward_change(validate_params({"ablate": {"reward_weights": {"forward_velocity": 0.4}}})) == ""
