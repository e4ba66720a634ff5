"""``vcal cycles``: list the built-in driving cycles, show one cycle's statistics and plot."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Optional

import typer

app = typer.Typer(
    help="Driving cycles: NEDC (UN R83), WLTC classes 1-3b (UN GTR 15) and CSV profiles.",
    no_args_is_help=True,
)


def _fail(message: str) -> None:
    typer.echo(f"error: {message}", err=True)
    raise typer.Exit(2)


@app.command("list")
def list_command() -> None:
    """List the built-in cycles with duration, distance, speeds and idle share."""
    from rich.console import Console
    from rich.markup import escape
    from rich.table import Table

    from engine_sim.cycles import CycleError, get_cycle, list_cycles

    table = Table(title="Built-in driving cycles")
    table.add_column("name", no_wrap=True, min_width=7)
    for header in ("duration\n[s]", "distance\n[km]", "v_max\n[km/h]", "mean\n[km/h]",
                   "idle share\n[%]"):
        table.add_column(escape(header), justify="right", no_wrap=True)
    try:
        for name in list_cycles():
            s = get_cycle(name).stats()
            table.add_row(name, f"{s.duration_s:.0f}", f"{s.distance_km:.3f}",
                          f"{s.v_max_kmh:.1f}", f"{s.v_mean_kmh:.1f}",
                          f"{100.0 * s.idle_share:.1f}")
    except CycleError as exc:
        _fail(str(exc))
    Console().print(table)


@app.command("show")
def show_command(
    name: Annotated[str, typer.Argument(help="Built-in cycle name or a .csv profile path.")],
    plot: Annotated[
        Optional[Path],
        typer.Option("--plot", help="Write a PNG of speed vs time to this file."),
    ] = None,
) -> None:
    """Show a cycle's statistics, phases and provenance; optionally plot it."""
    from rich.console import Console
    from rich.markup import escape
    from rich.table import Table

    from engine_sim.cycles import CycleError, get_cycle, plot_cycle

    try:
        cycle = get_cycle(name)
    except CycleError as exc:
        _fail(str(exc))
    s = cycle.stats()
    table = Table(title=escape(f"Cycle {cycle.name}"))
    table.add_column("quantity")
    table.add_column("value", justify="right")
    rows = [
        ("duration [s]", f"{s.duration_s:.1f}"),
        ("distance [km]", f"{s.distance_km:.4f}"),
        ("v_max [km/h]", f"{s.v_max_kmh:.1f}"),
        ("mean speed [km/h]", f"{s.v_mean_kmh:.2f}"),
        ("mean driving speed (v > 0) [km/h]", f"{s.v_mean_driving_kmh:.2f}"),
        ("idle share [%]", f"{100.0 * s.idle_share:.1f}"),
        ("stops [-]", f"{s.n_stops}"),
        ("samples [-]", f"{cycle.t_s.size}"),
        ("prescribed gears", "yes" if cycle.gear is not None else "no"),
    ]
    for label, value in rows:
        table.add_row(escape(label), value)
    for phase, t0, t1 in cycle.phases:
        table.add_row(escape(f"phase {phase} [s]"), f"{t0:.0f}-{t1:.0f} ({t1 - t0:.0f})")
    console = Console()
    console.print(table)
    console.print(f"source: {cycle.source}", soft_wrap=True, highlight=False, markup=False)
    if plot is not None:
        try:
            written = plot_cycle(cycle, plot)
        except OSError as exc:
            _fail(f"{plot}: cannot write the plot ({exc.strerror or exc})")
        console.print(f"plot written to {written}", highlight=False, markup=False)
