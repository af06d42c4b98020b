"""Thin Typer commands, one module per DVC stage, gathered into the `quadrl` console script."""
