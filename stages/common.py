"""Options and helpers shared by every stage command."""

from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Annotated

import typer

from pipeline.errors import PipelineError
from pipeline.params import Params, load_params

ParamsOption = Annotated[
    Path, typer.Option("--params", help="Parameter file (YAML); missing keys take their documented defaults.")
]


@contextmanager
def reported_errors() -> Iterator[None]:
    """A `PipelineError` inside the block is printed as `error: <message>` and exits with its `exit_code`
    (2 for bad parameters, 1 otherwise); any other exception is a bug and keeps its traceback."""
    try:
        yield
    except PipelineError as error:
        typer.echo(f"error: {error}", err=True)
        raise typer.Exit(code=error.exit_code) from None


def load_params_or_exit(path: Path) -> Params:
    """Load and validate `path`; on error print the message (file, dotted key, expectation) and exit 2."""
    with reported_errors():
        return load_params(path)


def _stage_folder(stage: str) -> object:
    return Annotated[Path, typer.Option(f"--{stage}", help=f"Output folder of the {stage} stage.")]


def timing_option(stage: str) -> object:
    """`--timing PATH`: the stage's wall times (default `reports/timing/<stage>.json`), kept out of its other
    outputs so that those are the same bytes on every rebuild."""
    return Annotated[Path, typer.Option("--timing", help=f"Wall times of the {stage} stage (JSON).")]


TerrainFolder = _stage_folder("terrain")
TeacherFolder = _stage_folder("teacher")
RolloutsFolder = _stage_folder("rollouts")
StudentFolder = _stage_folder("student")
"""Options naming an upstream stage's output folder (defaults: `data/<stage>`)."""
