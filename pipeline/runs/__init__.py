"""The work of each stage, one module per DVC stage (and per tool command): `run(...)` reads the stage's
inputs, calls the library below and writes the stage's outputs. `stages/` wraps each in a Typer command."""
