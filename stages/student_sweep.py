"""`quadrl student-sweep`: the student for several `student.seed` values as Ray tasks (a tool, not a stage)."""

from pathlib import Path
from typing import Annotated

import typer

from pipeline.runs import student_sweep as sweep
from stages.common import ParamsOption, RolloutsFolder, TeacherFolder, TerrainFolder, load_params_or_exit, reported_errors


def student_sweep(
    seeds: Annotated[str, typer.Option(help="Student seeds, comma-separated (e.g. 0,1,2,3,4).")],
    out: Annotated[Path, typer.Option(help="Folder of the seeds' outputs, seed<k>/ each.")] = Path(
        "data/student_sweep"),
    timing: Annotated[Path, typer.Option(help="Folder of the seeds' timing files (seed<k>.json).")] = Path(
        "reports/timing/student_sweep"),
    address: Annotated[str | None, typer.Option(
        help="Ray cluster to run on; default $RAY_ADDRESS, else a Ray instance started on this machine.")] = None,
    params: ParamsOption = Path("params.yaml"),
    rollouts: RolloutsFolder = Path("data/rollouts"),
    teacher: TeacherFolder = Path("data/teacher"),
    terrain: TerrainFolder = Path("data/terrain"),
    platform: Annotated[Path | None, typer.Option(
        help="A `quadrl platform` record (e.g. reports/platform.json): every seed must train on a machine of that "
             "floating-point platform, or the sweep stops before training it.")] = None,
) -> None:
    """Train the student stage's student once per seed (each with `student.train_threads` cores); seeds
    already trained with the same configuration are kept."""
    loaded = load_params_or_exit(params)
    with reported_errors():
        try:
            values = [int(part) for part in seeds.split(",") if part.strip()]
        except ValueError:
            raise typer.BadParameter(f"expected comma-separated integers, got {seeds!r}", param_hint="--seeds") from None
        inputs = {"rollouts": rollouts, "teacher": teacher, "terrain": terrain}
        result = sweep.run(loaded, values, inputs, out, timing, address=address, log=typer.echo,
                           platform=platform)
    typer.echo(f"student-sweep: {len(result['trained'])} seed(s) trained, {len(result['kept'])} kept")
