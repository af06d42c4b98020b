"""`quadrl params`: print the validated, fully defaulted parameters."""

from pathlib import Path

import typer
import yaml

from stages.common import ParamsOption, load_params_or_exit


def params(params: ParamsOption = Path("params.yaml")) -> None:
    """Validate the parameter file and print every parameter, defaults filled in, as YAML."""
    loaded = load_params_or_exit(params)
    typer.echo(yaml.safe_dump(loaded.model_dump(mode="json"), sort_keys=False), nl=False)
