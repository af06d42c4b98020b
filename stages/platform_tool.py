"""`quadrl platform`: write this machine's floating-point platform as JSON (a tool, not a stage)."""

import json
from pathlib import Path
from typing import Annotated

import typer

from stages.common import reported_errors


def platform(
    out: Annotated[Path | None, typer.Option(help="Write the record here (e.g. reports/platform.json); "
                                                  "without it, print it.")] = None,
) -> None:
    """The CPU, its vector extensions, torch's kernel level and the numeric libraries' versions: what decides a
    result's last bits, recorded by `make rebuild` beside the results it built."""
    from pipeline.runs import platform as tool

    with reported_errors():
        record = tool.run(out)
    typer.echo(json.dumps(record, indent=2))
