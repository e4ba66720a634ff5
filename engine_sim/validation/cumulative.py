"""Cumulative profiles (air, fuel, CO2, emissions) and their running relative deviation."""

from __future__ import annotations

import numpy as np


def cumulative(rate: np.ndarray, dt_s: float) -> np.ndarray:
    """Cumulative mass of a mass flow on a uniform grid: c[0] = 0, c[k] = dt·Σ_{j=1..k} rate[j] [kg].

    A flow sample stands for the mean over the tick that ends at it: vcal's engine
    reports the flow of the tick it has just integrated (so the cumulative fuel equals
    the run's ``fuel_mass_kg``), as an averaging sensor or a bench fuel balance does.

    >>> cumulative(np.array([1.0, 2.0, 3.0]), 0.5).tolist()
    [0.0, 1.0, 2.5]
    """
    r = np.asarray(rate, dtype=np.float64)
    out = np.empty_like(r)
    if r.size:
        out[0] = 0.0
        np.cumsum(r[1:] * dt_s, out=out[1:])
    return out


def running_relative_deviation_pct(cum_sim: np.ndarray, cum_meas: np.ndarray) -> np.ndarray:
    """(c_sim(t) − c_meas(t)) / c_meas(T) · 100 [%], T the end of the measurement.

    Referred to the measured end value (thesis fig 4.23), so the curve ends at the
    end-value error and is not amplified at the start where both are near zero.
    """
    end = float(cum_meas[-1])
    if end == 0.0:
        return np.full(np.shape(cum_meas), np.nan)
    return (np.asarray(cum_sim) - np.asarray(cum_meas)) / end * 100.0


def end_value_error_pct(cum_sim: np.ndarray, cum_meas: np.ndarray) -> float:
    """(c_sim(T) − c_meas(T)) / c_meas(T) · 100 [%]."""
    end = float(cum_meas[-1])
    return float((cum_sim[-1] - end) / end * 100.0) if end != 0.0 else float("nan")


def relative_difference_to_reference_pct(cum_var: np.ndarray, cum_ref: np.ndarray) -> np.ndarray:
    """Calibration variant against the reference (thesis fig 4.3): (c_var(t) − c_ref(t)) / c_ref(T) · 100 [%]."""
    return running_relative_deviation_pct(cum_var, cum_ref)
