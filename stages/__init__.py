"""Thin Typer commands, one module per DVC stage, gathered into the `quadrl` console script.

Each command imports its `pipeline.runs` module inside the function, so that `quadrl --help` (and shell
completion) load neither torch, SB3 nor MuJoCo (tests/test_cli.py checks it)."""
