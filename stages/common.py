"""Options and helpers shared by every stage command."""

from pathlib import Path
from typing import Annotated

import typer

from pipeline.params import Params, ParamsError, load_params

ParamsOption = Annotated[
    Path, typer.Option("--params", help="Parameter file (YAML); missing keys take their documented defaults.")
]


def load_params_or_exit(path: Path) -> Params:
    """Load and validate `path`; on error print the message (file, dotted key, expectation) and exit 2."""
    try:
        return load_params(path)
    except ParamsError as error:
        typer.echo(f"error: {error}", err=True)
        raise typer.Exit(code=2) from None


def _stage_folder(stage: str) -> object:
    return Annotated[Path, typer.Option(f"--{stage}", help=f"Output folder of the {stage} stage.")]


TerrainFolder = _stage_folder("terrain")
TeacherFolder = _stage_folder("teacher")
RolloutsFolder = _stage_folder("rollouts")
StudentFolder = _stage_folder("student")
"""Options naming an upstream stage's output folder (defaults: `data/<stage>`)."""
