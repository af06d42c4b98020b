"""Parameter loading: defaults, and a named-key error for every kind of bad input."""

from pathlib import Path

import pytest

from pipeline.params import LEVEL_NAMES, Params, ParamsError, load_params, validate_params
from tests.conftest import REPO_ROOT


def test_repo_params_file_loads_and_fills_defaults():
    params = load_params(REPO_ROOT / "params.yaml")
    assert params.terrain.resolution == Params().terrain.resolution
    assert [name for name, _ in params.terrain.levels.items()] == list(LEVEL_NAMES)


def test_empty_file_gives_all_defaults(tmp_path: Path):
    path = tmp_path / "params.yaml"
    path.write_text("")
    assert load_params(path) == Params()


def test_params_are_frozen():
    with pytest.raises(Exception):
        Params().terrain.seed = 5  # type: ignore[misc]


@pytest.mark.parametrize(
    ("raw", "expected"),
    [
        ({"terrain": {"sed": 1}}, "terrain.sed: unknown key"),
        ({"teach": {}}, "teach: unknown key"),
        ({"terrain": {"length": "long"}}, "terrain.length: Input should be a valid number"),
        ({"terrain": {"levels": {"flat": {"roughness": -0.1}}}}, "terrain.levels.flat.roughness: Input should be greater than or equal to 0"),
        ({"terrain": {"levels": {"stairs": {}}}}, "terrain.levels.stairs: unknown key"),
        ({"terrain": {"seed": 2, "eval_seed": 2}}, "terrain: eval_seed must differ from seed"),
        ({"terrain": {"train_levels": {"stairs": {}}}}, "terrain.train_levels.stairs: unknown key"),
        ({"terrain": {"train_levels": {"steep_slopes": {"slope_deg_min": 20, "slope_deg_max": 10}}}},
         "terrain.train_levels.steep_slopes: slope_deg_min (20.0) must be <= slope_deg_max"),
        ({"teacher": {"ppo": {"mirror_weight": -1}}}, "teacher.ppo.mirror_weight: Input should be greater than or equal to 0"),
        ({"terrain": {"levels": {"steep_slopes": {"slope_deg_min": 20, "slope_deg_max": 10}}}}, "terrain.levels.steep_slopes: slope_deg_min (20.0) must be <= slope_deg_max"),
    ],
)
def test_bad_values_name_file_and_dotted_key(raw, expected):
    with pytest.raises(ParamsError) as error:
        validate_params(raw, "my/params.yaml")
    message = str(error.value)
    assert message.startswith("my/params.yaml: ")
    assert expected in message


def test_wrong_value_is_quoted_in_message():
    with pytest.raises(ParamsError, match=r"\(got 'long'\)"):
        validate_params({"terrain": {"length": "long"}}, "p.yaml")


def test_missing_file(tmp_path: Path):
    with pytest.raises(ParamsError, match="nope.yaml: parameter file not found"):
        load_params(tmp_path / "nope.yaml")


def test_unparsable_yaml(tmp_path: Path):
    path = tmp_path / "bad.yaml"
    path.write_text("terrain: [unclosed\n")
    with pytest.raises(ParamsError, match="bad.yaml: not valid YAML"):
        load_params(path)


def test_top_level_must_be_mapping(tmp_path: Path):
    path = tmp_path / "list.yaml"
    path.write_text("- 1\n- 2\n")
    with pytest.raises(ParamsError, match="list.yaml: expected a mapping"):
        load_params(path)


def test_every_field_is_documented():
    def walk(model_class, prefix):
        for name, field in model_class.model_fields.items():
            assert field.description, f"{prefix}{name} has no docstring"
            annotation = field.annotation
            if isinstance(annotation, type) and hasattr(annotation, "model_fields"):
                walk(annotation, f"{prefix}{name}.")

    walk(Params, "")


NAN, INF = float("nan"), float("inf")


@pytest.mark.parametrize(
    ("raw", "expected"),
    [
        # non-finite floats: every range check is false for NaN, so they are refused by type
        ({"env": {"reward": {"weights": {"alive": NAN}}}}, r"env\.reward\.weights\.alive: Input should be a finite number"),
        ({"env": {"randomization": {"motor_strength": [0.9, INF]}}}, r"motor_strength\.1: Input should be a finite"),
        ({"env": {"randomization": {"added_base_mass": [-0.5, NAN]}}}, r"added_base_mass\.1: Input should be a finite"),
        ({"ablate": {"ent_coefs": [NAN]}}, r"ablate\.ent_coefs\.0: Input should be a finite"),
        ({"teacher": {"ppo": {"ent_coef": INF}}}, r"teacher\.ppo\.ent_coef: Input should be a finite"),
        # values with no physical sense
        ({"env": {"termination": {"episode_length_s": 0.001}}}, r"episode_length_s \(0\.001 s\) must last at least 2"),
        ({"env": {"control_dt": 100}}, r"env\.control_dt: Input should be less than or equal to 0\.1"),
        ({"env": {"randomization": {"added_base_mass": [-100, -100]}}}, r"added_base_mass must lie in \[-3, 10\]"),
        ({"env": {"randomization": {"motor_strength": [1e30, 1e30]}}}, r"motor_strength must lie in \(0, 2\]"),
        ({"env": {"randomization": {"friction": [0.0, 1.0]}}}, r"friction must lie in \(0, 3\]"),
        ({"student": {"history_steps": 600}}, r"student\.history_steps \(600\) must not exceed rollouts\.steps_per_level"),
        ({"env": {"num_envs": True}}, r"env\.num_envs: expected a number, got a boolean"),
        ({"env": {"reward": {"weights": {"alive": True}}}}, r"env\.reward\.weights: expected a number, got a boolean"),
        # rules that used to fail only later, in a stage
        ({"env": {"observation": {"groups": ["privileged"]}}}, r"env\.observation\.groups .* must include 'proprio'"),
        ({"env": {"observation": {"groups": ["proprio", "privileged"]}}},
         r"env\.observation\.groups .* must include 'command': the student reads the yaw-rate command"),
        ({"env": {"reward": {"weights": {"forward_velocity": 0, "body_motion": 0, "joint_velocity": 0,
                                         "joint_torque": 0}}}}, r"every reward term has weight 0"),
        # the ablation's perturbed evaluation
        ({"ablate": {"perturbation": {"levels": ["steep_slopes", "stairs"]}}},
         r"ablate\.perturbation\.levels: unknown level\(s\) \['stairs'\]; levels: \['flat', 'gentle_slopes', "
         r"'steep_slopes', 'hills_rough'\]"),
        ({"ablate": {"perturbation": {"levels": []}}}, r"ablate\.perturbation\.levels: must list at least one level"),
        ({"ablate": {"perturbation": {"levels": ["flat", "flat"]}}}, r"ablate\.perturbation\.levels: .* none twice"),
        ({"ablate": {"perturbation": {"friction": 0}}},
         r"ablate\.perturbation\.friction: Input should be greater than 0 \(got 0\)"),
        ({"ablate": {"perturbation": {"friction": 3.5}}}, r"ablate\.perturbation\.friction: Input should be less"),
        ({"ablate": {"perturbation": {"push_velocity": -0.5}}},
         r"ablate\.perturbation\.push_velocity: Input should be greater than or equal to 0 \(got -0\.5\)"),
        ({"ablate": {"perturbation": {"push_interval_s": 0}}}, r"ablate\.perturbation\.push_interval_s: Input should"),
        ({"ablate": {"perturbation": {"episodes": 0}}}, r"ablate\.perturbation\.episodes: Input should be greater"),
        ({"ablate": {"perturbation": {"pushes": 1.0}}}, r"ablate\.perturbation\.pushes: unknown key"),
    ],
)
def test_non_finite_and_absurd_values_are_refused_by_key(raw, expected):
    with pytest.raises(ParamsError, match=expected):
        validate_params(raw)


def test_booleans_stay_booleans():
    params = validate_params({"env": {"randomization": {"enabled": False}}, "student": {"imu": False}})
    assert params.env.randomization.enabled is False and params.student.imu is False


def test_a_section_written_twice_is_named(tmp_path: Path):
    path = tmp_path / "params.yaml"
    path.write_text("env:\n  num_envs: 4\nteacher:\n  seed: 1\nenv:\n  num_envs: 8\n")
    with pytest.raises(ParamsError, match=r"params\.yaml: not valid YAML: key 'env' is written twice \(lines 1 and 5\)"):
        load_params(path)


def test_a_key_written_twice_inside_a_section_is_named(tmp_path: Path):
    path = tmp_path / "params.yaml"
    path.write_text("env:\n  num_envs: 4\n  num_envs: 8\n")
    with pytest.raises(ParamsError, match=r"key 'num_envs' is written twice"):
        load_params(path)


def test_a_file_that_is_not_utf8_is_named(tmp_path: Path):
    path = tmp_path / "params.yaml"
    path.write_bytes(b"env:\n  num_envs: 4 \xff\n")
    with pytest.raises(ParamsError, match=r"params\.yaml: not UTF-8 text \(byte 19"):
        load_params(path)


def test_perturbation_defaults_and_episodes_fall_back_to_the_evaluations():
    ablate = validate_params({"ablate": {"eval_episodes": 6}}).ablate
    perturbation = ablate.perturbation
    assert perturbation.levels == ("steep_slopes", "hills_rough") and set(perturbation.levels) <= set(LEVEL_NAMES)
    assert (perturbation.push_velocity, perturbation.push_interval_s, perturbation.friction) == (1.0, 4.0, 0.3)
    assert perturbation.episodes is None and ablate.perturbation_episodes == 6
    assert validate_params({"ablate": {"perturbation": {"episodes": 3}}}).ablate.perturbation_episodes == 3
