"""The ``vcal`` command line: thin commands over the engine_sim library."""

from __future__ import annotations

import typer

from . import config as config_cmd
from . import cycles as cycles_cmd
from .plugins import plugins_command
from .run import run_command

app = typer.Typer(
    name="vcal",
    help="vcal — virtual calibration bench for turbocharged DI spark-ignition engines.",
    no_args_is_help=True,
    pretty_exceptions_enable=False,
    add_completion=False,
)
app.command("run")(run_command)
app.command("plugins")(plugins_command)
app.add_typer(config_cmd.app, name="config")
app.add_typer(cycles_cmd.app, name="cycles")

if __name__ == "__main__":  # pragma: no cover
    app()
