"""`quadrl screenshot`: a PNG of a Rerun recording as the web viewer shows it, without a display (a tool,
not a stage and not a test; needs headless Chromium, Debian package `chromium`)."""

from pathlib import Path
from typing import Annotated

import typer

from stages.common import reported_errors


def screenshot(
    recording: Annotated[Path, typer.Argument(help="The .rrd file to show.")],
    out: Annotated[Path, typer.Option(help="PNG to write.")] = Path("reports/screenshots/recording.png"),
    width: Annotated[int, typer.Option(help="Window width, pixels.", min=320)] = 1600,
    height: Annotated[int, typer.Option(help="Window height, pixels.", min=240)] = 900,
    settle: Annotated[float, typer.Option(help="Seconds to let the viewer load and draw before the shot.", min=1)] = 25.0,
) -> None:
    """Serve RECORDING with `rerun --web-viewer`, open it in headless Chromium and save what it shows."""
    from pipeline.runs import screenshot as tool

    with reported_errors():
        path = tool.screenshot(recording, out, width=width, height=height, settle_s=settle)
    typer.echo(f"{path}: {recording} in the Rerun web viewer, {width} x {height}")
