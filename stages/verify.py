"""`quadrl verify`: check the workspace's outputs against a reference `dvc.lock` (a tool, not a stage)."""

from pathlib import Path
from typing import Annotated

import typer

from stages.common import reported_errors


def verify(
    reference: Annotated[Path, typer.Option(help="The lock whose results are expected (e.g. the committed one).")],
    current: Annotated[Path, typer.Option(help="The lock `dvc repro` just wrote.")] = Path("dvc.lock"),
) -> None:
    """Every output's hash in CURRENT equals REFERENCE's (timing files aside); exit 1 naming each that differs."""
    from pipeline.runs import verify as tool

    with reported_errors():
        comparison = tool.run(reference, current)
    typer.echo(f"verify: all {len(comparison.compared)} outputs equal {reference} (timing files aside)")
