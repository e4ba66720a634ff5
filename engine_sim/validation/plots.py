"""Report plots as PNG bytes (matplotlib, Agg canvas; no display, no global pyplot state)."""

from __future__ import annotations

import io

import numpy as np

from .normalise import normalised_profiles

C_MEAS, C_SIM, C_TARGET, C_BAND = "#1f77b4", "#d62728", "#555555", "#2ca02c"


def _figure(w: float, h: float):
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(w, h), dpi=90, layout="constrained")
    FigureCanvasAgg(fig)
    return fig


def _png(fig) -> bytes:
    buf = io.BytesIO()
    fig.savefig(buf, format="png")
    return buf.getvalue()


def overlay_png(t: np.ndarray, pairs: list[tuple[str, str, np.ndarray, np.ndarray]]) -> bytes:
    """Normalised measured and simulated profiles (eqs 4.1–4.4), one axis per signal."""
    fig = _figure(10.0, 1.9 * len(pairs) + 0.4)
    axes = fig.subplots(len(pairs), 1, sharex=True, squeeze=False)[:, 0]
    for ax, (name, unit, sim, meas) in zip(axes, pairs):
        m, s, ref = normalised_profiles(meas, sim)
        ax.plot(t, m, color=C_MEAS, lw=1.0, label="measurement")
        ax.plot(t, s, color=C_SIM, lw=0.9, ls="--", label="simulation")
        ax.set_ylabel(f"{name}\n[% of {ref:.4g} {unit}]", fontsize=8)
        ax.grid(alpha=0.3)
    axes[0].legend(loc="upper right", fontsize=8)
    axes[-1].set_xlabel("time [s]")
    return _png(fig)


def cumulative_png(t: np.ndarray, name: str, sim: np.ndarray, meas: np.ndarray, running_pct: np.ndarray,
                   band_pct: float, labels: tuple[str, str] = ("measurement", "simulation")) -> bytes:
    """Cumulative profiles referred to the measured end value, and the running deviation with a ±band."""
    fig = _figure(10.0, 4.2)
    ax1, ax2 = fig.subplots(2, 1, sharex=True)
    end = meas[-1] if meas[-1] != 0 else 1.0
    ax1.plot(t, meas / end * 100.0, color=C_MEAS, lw=1.2, label=labels[0])
    ax1.plot(t, sim / end * 100.0, color=C_SIM, lw=1.0, ls="--", label=labels[1])
    ax1.set_ylabel(f"cumulative {name}\n[% of end {labels[0]}]", fontsize=8)
    ax1.legend(loc="upper left", fontsize=8)
    ax1.grid(alpha=0.3)
    ax2.axhspan(-band_pct, band_pct, color=C_BAND, alpha=0.15, label=f"±{band_pct:g} %")
    ax2.plot(t, running_pct, color=C_SIM, lw=1.0)
    ax2.set_ylabel("running rel. deviation\n[%]", fontsize=8)
    ax2.set_xlabel("time [s]")
    lim = max(2.0 * band_pct, float(np.nanmax(np.abs(running_pct))) * 1.1 if running_pct.size else 0.0)
    ax2.set_ylim(-lim, lim)
    ax2.legend(loc="upper left", fontsize=8)
    ax2.grid(alpha=0.3)
    return _png(fig)


def speed_trace_png(t: np.ndarray, v_target: np.ndarray | None, v_meas: np.ndarray | None, v_sim: np.ndarray,
                    tol_kmh: float, zoom: list[tuple[float, float]]) -> bytes:
    """Speed trace with the ±tolerance band around the target (or the measurement) and zoom windows."""
    ref = v_target if v_target is not None else v_meas
    n_zoom = len(zoom)
    fig = _figure(10.0, 3.0 + 2.3 * ((n_zoom + 2) // 3))
    gs = fig.add_gridspec(1 + (n_zoom + 2) // 3, 3, height_ratios=[1.3] + [1.0] * ((n_zoom + 2) // 3))
    ax = fig.add_subplot(gs[0, :])
    axes = [ax] + [fig.add_subplot(gs[1 + j // 3, j % 3]) for j in range(n_zoom)]
    for j, a in enumerate(axes):
        if ref is not None:
            a.fill_between(t, ref * 3.6 - tol_kmh, ref * 3.6 + tol_kmh, color=C_BAND, alpha=0.2, lw=0,
                           label=f"{'target' if v_target is not None else 'measurement'} ±{tol_kmh:g} km/h")
        if v_target is not None:
            a.plot(t, v_target * 3.6, color=C_TARGET, lw=0.8, label="target")
        if v_meas is not None:
            a.plot(t, v_meas * 3.6, color=C_MEAS, lw=1.0, label="measurement")
        a.plot(t, v_sim * 3.6, color=C_SIM, lw=0.9, ls="--", label="simulation")
        a.grid(alpha=0.3)
        if j > 0:
            t0, t1 = zoom[j - 1]
            sel = (t >= t0) & (t <= t1)
            a.set_xlim(t0, t1)
            if sel.any():
                vals = [v_sim[sel]] + [x[sel] for x in (ref, v_meas) if x is not None]
                lo, hi = min(float(v.min()) for v in vals) * 3.6, max(float(v.max()) for v in vals) * 3.6
                a.set_ylim(lo - tol_kmh - 1.0, hi + tol_kmh + 1.0)
            a.set_title(f"zoom {t0:.0f}-{t1:.0f} s", fontsize=8)
            a.tick_params(labelsize=7)
            ax.axvspan(t0, t1, color="#ff7f0e", alpha=0.12)
    ax.set_ylabel("speed [km/h]")
    ax.set_xlabel("time [s]")
    ax.legend(loc="upper left", fontsize=8, ncol=4)
    return _png(fig)


def zoom_windows(t: np.ndarray, err: np.ndarray, n: int = 3, width_s: float = 40.0) -> list[tuple[float, float]]:
    """Up to n non-overlapping windows around the largest |err| (the worst excursions)."""
    out: list[tuple[float, float]] = []
    if t.size < 2:
        return out
    order = np.argsort(-np.abs(err))
    for i in order:
        c = float(t[i])
        if any(a - width_s / 2 <= c <= b + width_s / 2 for a, b in out):
            continue
        a = max(float(t[0]), c - width_s / 2)
        b = min(float(t[-1]), a + width_s)
        out.append((a, b))
        if len(out) == n:
            break
    return sorted(out)


def profiles_png(t: np.ndarray, name: str, curves: list[tuple[str, np.ndarray]], ylabel: str) -> bytes:
    """Several curves on one axis (the variant comparison)."""
    fig = _figure(10.0, 3.0)
    ax = fig.subplots()
    for j, (label, y) in enumerate(curves):
        ax.plot(t, y, lw=1.1, color=f"C{j}", label=label)
    ax.axhline(0.0, color="#888888", lw=0.6)
    ax.set_ylabel(ylabel, fontsize=8)
    ax.set_xlabel("time [s]")
    ax.set_title(name, fontsize=9)
    ax.legend(loc="best", fontsize=8)
    ax.grid(alpha=0.3)
    return _png(fig)
