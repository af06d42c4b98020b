"""The `quadrl` command: one subcommand per DVC stage, plus tools."""

import typer

from stages.ablate import ablate
from stages.bench import bench
from stages.evaluate import evaluate
from stages.params_tool import params
from stages.record import record
from stages.report import report
from stages.rollouts import rollouts
from stages.student import student
from stages.student_sweep import student_sweep
from stages.teacher import teacher
from stages.terrain import terrain
from stages.verify import verify

app = typer.Typer(
    name="quadrl",
    help="Teacher-student RL for Unitree Go2 locomotion in MuJoCo. Each stage command is one DVC stage.",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
)
app.command(help="Generate the curriculum terrains (stage `terrain`).")(terrain)
app.command(help="Train the PPO teacher with privileged observations (stage `teacher`).")(teacher)
app.command(help="Record the teacher on every level (stage `rollouts`).")(rollouts)
app.command(help="Train the proprioceptive student: behaviour cloning, DAgger, PPO fine-tuning (stage `student`).")(student)
app.command(help="Evaluate teacher and student on every level, with Rerun recordings (stage `evaluate`).")(evaluate)
app.command(help="Train and evaluate the teacher ablation grid as Ray tasks (stage `ablate`).")(ablate)
app.command(help="Write reports/README.md from the stage outputs (stage `report`).")(report)
app.command(help="Record one policy on one level as a Rerun file (a tool, not a stage).")(record)
app.command(help="Print the validated, fully defaulted parameters.")(params)
app.command(help="Benchmark simulation and PPO throughput (a tool, not a stage).")(bench)
app.command("student-sweep", help="Train the student for several seeds as Ray tasks (a tool, not a stage).")(student_sweep)
app.command(help="Check the outputs against a reference dvc.lock, timing files aside (a tool, not a stage).")(verify)

if __name__ == "__main__":
    app()
