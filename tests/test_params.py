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
