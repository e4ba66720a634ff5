"""Plots of the engine bench (matplotlib, Agg, imported only when used)."""

from __future__ import annotations

from pathlib import Path

import numpy as np


def plot_sweep(result, path: str | Path) -> Path:
    """Full-load, NA and drag curves; BSFC contours over speed x brake torque."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(9, 6.5))
    FigureCanvasAgg(fig)
    ax = fig.add_subplot(1, 1, 1)
    n = result.speeds_rpm
    ax.plot(n, result.full_load_torque_Nm, "k-o", label="full load")
    ax.plot(n, result.na_torque_Nm, "k--", label="naturally aspirated")
    ax.plot(n, -result.drag_torque_Nm, "k:", label="motoring (fuel cut-off)")
    tq = result.grid("torque_Nm")
    bsfc = result.grid("bsfc_g_per_kWh")
    N = np.repeat(n[:, None], tq.shape[1], axis=1)
    ok = np.isfinite(bsfc) & (tq > 0)
    if ok.sum() >= 4 and tq.shape[1] >= 2 and n.size >= 2:
        cs = ax.tricontour(N[ok], tq[ok], bsfc[ok], levels=[215, 225, 235, 250, 275, 300, 350, 400], cmap="viridis")
        ax.clabel(cs, fmt="%.0f", fontsize=8)
    ax.scatter(N[ok], tq[ok], s=8, c="0.5")
    ax.set_xlabel("engine speed [1/min]")
    ax.set_ylabel("brake torque [N m]")
    ax.set_title("engine bench: full load and BSFC [g/kWh]")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="lower right")
    fig.savefig(path, dpi=110)
    return Path(path)
