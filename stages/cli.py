"""The `quadrl` command: one subcommand per DVC stage, plus tools.

A command's module is imported only when that command runs (or completes, or shows its own help), so that
`quadrl --help` and shell completion of the command names load neither torch, SB3 nor MuJoCo
(tests/test_cli.py checks it). The stage modules stay as they are: each is a code dependency of its DVC
stage, and an edit there would rerun the stage.
"""

import importlib

import click
import typer
from typer.core import TyperGroup

COMMANDS = {
    "terrain": ("stages.terrain", "Generate the curriculum terrains (stage `terrain`)."),
    "teacher": ("stages.teacher", "Train the PPO teacher with privileged observations (stage `teacher`)."),
    "rollouts": ("stages.rollouts", "Record the teacher on every level (stage `rollouts`)."),
    "student": ("stages.student",
                "Train the proprioceptive student: behaviour cloning, DAgger, PPO fine-tuning (stage `student`)."),
    "evaluate": ("stages.evaluate",
                 "Evaluate teacher and student on every level, with Rerun recordings (stage `evaluate`)."),
    "ablate": ("stages.ablate", "Train and evaluate the teacher ablation grid as Ray tasks (stage `ablate`)."),
    "report": ("stages.report", "Write reports/README.md and reports/headline.json from the stage outputs (stage `report`)."),
    "ablate-budget": ("stages.ablate_budget",
                      "Train the default ablation cell in segments: the step budget at which it walks (a tool, not a stage)."),
    "student-sweep": ("stages.student_sweep", "Train the student for several seeds as Ray tasks (a tool, not a stage)."),
    "student-bar": ("stages.student_bar",
                    "Judge the student bar for several students (seeds) on the evaluation levels (a tool, not a stage)."),
    "blind-teacher": ("stages.blind_teacher",
                      "Count the teacher's falls once its terrain fields read as level ground (a tool, not a stage)."),
    "record": ("stages.record", "Record one policy on one level as a Rerun file (a tool, not a stage)."),
    "falls": ("stages.falls", "Classify every fall of a policy on evaluation levels: trigger, motion, category (a tool, not a stage)."),
    "transfer-check": ("stages.transfer_check",
                       "Train a teacher under cheaper physics and judge it under today's (a tool, not a stage)."),
    "gait-check": ("stages.gait_check",
                   "Train a teacher with a mirror-symmetry loss and judge its gait against the stage's (a tool, not a stage)."),
    "kl-probe": ("stages.kl_probe",
                 "The KL one PPO update causes per learning rate, noise and minibatch size (a tool, not a stage)."),
    "params": ("stages.params_tool", "Print the validated, fully defaulted parameters."),
    "bench": ("stages.bench", "Benchmark simulation and PPO throughput (a tool, not a stage)."),
    "screenshot": ("stages.screenshot", "Screenshot a recording in Rerun's web viewer with headless Chromium (a tool, not a stage)."),
    "verify": ("stages.verify", "Check the outputs against a reference dvc.lock, timing files aside (a tool, not a stage)."),
    "platform": ("stages.platform_tool", "Record this machine's floating-point platform (a tool, not a stage)."),
}
"""Command name -> (module defining a function of that name, dashes as underscores, one-line help), in the order `--help` lists them."""


def load_command(name: str) -> click.Command:
    """The click command of `name`: its module imported, its function wrapped by Typer."""
    module, help_text = COMMANDS[name]
    single = typer.Typer(pretty_exceptions_enable=False)
    single.command(name=name, help=help_text)(getattr(importlib.import_module(module), name.replace("-", "_")))
    return typer.main.get_command(single)


class LazyCommands(TyperGroup):
    """Lists the commands from `COMMANDS` without importing them; imports one when it is invoked."""

    def list_commands(self, ctx: click.Context) -> list[str]:
        return list(COMMANDS)

    def get_command(self, ctx: click.Context, name: str) -> click.Command | None:
        """A stand-in carrying the name and help (for the command list and name completion)."""
        return click.Command(name, help=COMMANDS[name][1]) if name in COMMANDS else None

    def resolve_command(self, ctx: click.Context, args: list[str]):
        name = click.utils.make_str(args[0])
        if name in COMMANDS:
            return name, load_command(name), args[1:]
        return super().resolve_command(ctx, args)


app = typer.Typer(
    name="quadrl",
    cls=LazyCommands,
    help="Teacher-student RL for Unitree Go2 locomotion in MuJoCo. Each stage command is one DVC stage.",
    no_args_is_help=True,
    add_completion=True,
    pretty_exceptions_enable=False,
)


@app.callback()
def main() -> None:
    """Teacher-student RL for Unitree Go2 locomotion in MuJoCo. Each stage command is one DVC stage."""


if __name__ == "__main__":
    app()
