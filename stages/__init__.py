"""Thin Typer commands, one module per DVC stage, gathered into the `quadrl` console script (stages/cli.py,
which imports a command's module only when that command runs)."""
