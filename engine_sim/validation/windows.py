"""Per-window statistics: the deviation of each signal within cycle phases or fixed windows."""

from __future__ import annotations

import numpy as np


def fixed_windows(t0_s: float, t1_s: float, length_s: float) -> list[tuple[str, float, float]]:
    """Consecutive windows of ``length_s`` over [t0, t1] (the last one may be shorter)."""
    out = []
    a = t0_s
    k = 1
    while a < t1_s - 1e-9:
        b = min(a + length_s, t1_s)
        out.append((f"w{k}", a, b))
        a, k = b, k + 1
    return out


def window_stats(t_s: np.ndarray, sim: np.ndarray, meas: np.ndarray,
                 windows: list[tuple[str, float, float]]) -> list[dict]:
    """For each window (name, start, end) [s]: samples, mean of meas and sim, mean deviation, RMSE.

    A sample at t belongs to the window when start ≤ t < end (the last window includes its end).
    """
    rows = []
    t = np.asarray(t_s)
    for j, (name, a, b) in enumerate(windows):
        last = j == len(windows) - 1
        sel = (t >= a) & ((t <= b) if last else (t < b))
        if not sel.any():
            continue
        d = sim[sel] - meas[sel]
        rows.append({"window": name, "start_s": float(a), "end_s": float(b), "samples": int(sel.sum()),
                     "mean_meas": float(meas[sel].mean()), "mean_sim": float(sim[sel].mean()),
                     "mean_deviation": float(d.mean()), "rmse": float(np.sqrt(np.mean(d * d)))})
    return rows
