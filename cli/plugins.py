"""``vcal plugins``: the registered sub-models and their parameters."""

from __future__ import annotations

from typing import Annotated, Optional

import typer


def plugins_command(
    kind: Annotated[Optional[str], typer.Argument(help="only this kind (engine, ecu, driver, ...)")] = None,
    params: Annotated[bool, typer.Option("--params", help="list each model's parameters")] = False,
) -> None:
    """List the sub-models in the registry (built-in and from `vcal.plugins` entry points)."""
    from rich.console import Console
    from rich.table import Table

    from engine_sim import registry

    from .common import fail

    entries = registry.entries(kind)
    if kind is not None and not entries:
        fail(f"no models of kind '{kind}' (kinds: {', '.join(registry.kinds())})")
    table = Table(title="vcal sub-models")
    for col in ("kind", "model", "origin", "summary"):
        table.add_column(col)
    if params:
        table.add_column("parameters")
    for e in entries:
        row = [e.kind, e.name, e.origin, e.summary]
        if params:
            row.append(", ".join(n for n in e.params.model_fields if n != "model"))
        table.add_row(*row)
    Console(width=200).print(table)
