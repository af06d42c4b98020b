"""`quadrl verify`: check the workspace's outputs against a reference `dvc.lock` (a tool, not a stage)."""

from pathlib import Path
from typing import Annotated

import typer

from stages.common import reported_errors


def verify(
    reference: Annotated[Path, typer.Option(help="The lock whose results are expected (e.g. the committed one).")],
    current: Annotated[Path, typer.Option(help="The lock `dvc repro` just wrote.")] = Path("dvc.lock"),
    reference_episodes: Annotated[Path | None, typer.Option(
        help="The committed reports/evaluation/episodes.csv: when the bytes differ on another machine, the "
             "regenerated evaluation is compared with it within 95 % intervals.")] = None,
    current_episodes: Annotated[Path, typer.Option(help="The episodes `dvc repro` just wrote.")] = Path(
        "reports/evaluation/episodes.csv"),
    reference_platform: Annotated[Path | None, typer.Option(
        help="The platform record of the machine that built the reference (reports/platform.json).")] = None,
    exact: Annotated[bool, typer.Option(help="Accept only equal bytes, never the episode comparison.")] = False,
) -> None:
    """Every output's hash in CURRENT equals REFERENCE's (timing files aside), or, on another machine, the
    evaluation agrees with the reference's episodes; exit 1 naming what differs otherwise."""
    from pipeline.runs import verify as tool

    with reported_errors():
        result = tool.run(reference, current, None if exact else reference_episodes, current_episodes,
                          reference_platform)
    if result.exact:
        typer.echo(f"verify: all {len(result.comparison.compared)} outputs equal {reference} (timing files aside)")
        return
    mismatches = result.comparison.mismatches
    platform = ("not recorded" if result.platform_differences is None
                else "; ".join(result.platform_differences))
    typer.echo(f"verify: {len(mismatches)} of {len(result.comparison.compared)} outputs differ in their bytes from "
               f"{reference}:\n  " + "\n  ".join(mismatches))
    typer.echo(f"This machine's floating-point platform against the reference's: {platform}.")
    typer.echo(f"The evaluation agrees with {reference_episodes} (intervals of current - reference, "
               f"{tool.FAMILY_CONFIDENCE:.0%} for all together):\n  "
               + "\n  ".join(cell.line() for cell in result.evaluation))
    typer.echo("verify: the results are reproduced, not byte for byte (README, \"Same inputs, same bytes\").")
