"""Shared fixtures: tiny parameters that keep every stage fast."""

from pathlib import Path

import pytest
import yaml

REPO_ROOT = Path(__file__).resolve().parents[1]

TINY_PARAMS = {
    "terrain": {"seed": 3, "eval_seed": 4, "length": 8.0, "width": 3.0, "resolution": 0.1, "spawn_pad": 1.5},
}


@pytest.fixture
def tiny_params_file(tmp_path: Path) -> Path:
    """A params.yaml with small terrains."""
    path = tmp_path / "params.yaml"
    path.write_text(yaml.safe_dump(TINY_PARAMS))
    return path
