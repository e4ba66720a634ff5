"""Helpers shared by the commands: one-line errors with exit code 2."""

from __future__ import annotations

import typer

EXIT_BAD_INPUT = 2


def fail(message: str, code: int = EXIT_BAD_INPUT) -> None:
    """Print ``error: message`` on stderr (no traceback) and exit."""
    typer.echo(f"error: {message}", err=True)
    raise typer.Exit(code)


def load_run_or_exit(path):
    """Load and validate a run file; a ConfigError ends the command with exit code 2."""
    from engine_sim.config import ConfigError
    from engine_sim.config.schema import load_run

    try:
        return load_run(path)
    except ConfigError as exc:
        fail(str(exc))
