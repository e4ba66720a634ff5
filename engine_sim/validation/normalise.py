"""Normalised profiles of measurement and simulation (thesis eqs 4.1–4.4)."""

from __future__ import annotations

import numpy as np


def normalisation_reference(meas: np.ndarray) -> float:
    """Reference value of the normalised profiles [unit of the signal].

    - non-negative profile: max(meas)            (eqs 4.1, 4.2)
    - continuously non-positive profile: -min(meas)  (eqs 4.3, 4.4; e.g. friction torque)
    - mixed signs: the largest measured peak, max|meas| (thesis: "referred to the maximum
      measured peak"; the absolute peak keeps both profiles within ±100 %)

    Returns 0 for an all-zero measurement (nothing to normalise to).
    """
    meas = np.asarray(meas, dtype=np.float64)
    lo, hi = float(meas.min()), float(meas.max())
    if lo >= 0.0:
        return hi
    if hi <= 0.0:
        return -lo
    return max(hi, -lo)


def normalised_profiles(meas: np.ndarray, sim: np.ndarray) -> tuple[np.ndarray, np.ndarray, float]:
    """meas_rel(t) = meas(t)/ref·100 %, sim_rel(t) = sim(t)/ref·100 % with the measured reference.

    Thesis eqs 4.1–4.4 (Dorsch 2016, section 4.2): both profiles are referred to the
    measurement, so the simulated one may exceed 100 %.

    Parameters
    ----------
    meas, sim : measured and simulated profile on the same grid [any unit, the same]

    Returns
    -------
    meas_rel, sim_rel : [%]; ref : the reference value [unit]; all-NaN profiles if ref is 0.

    >>> m, s, ref = normalised_profiles(np.array([0.0, 2.0, 4.0]), np.array([1.0, 2.0, 5.0]))
    >>> ref, m.tolist(), s.tolist()
    (4.0, [0.0, 50.0, 100.0], [25.0, 50.0, 125.0])
    """
    ref = normalisation_reference(meas)
    if ref == 0.0:
        nan = np.full(np.shape(meas), np.nan)
        return nan, nan.copy(), 0.0
    return np.asarray(meas) / ref * 100.0, np.asarray(sim) / ref * 100.0, ref
