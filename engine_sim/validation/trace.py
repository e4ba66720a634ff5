"""Speed-trace tolerance: share of time outside a ±band and the longest excursion."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass
class TraceTolerance:
    tolerance_kmh: float
    share_outside: float  # [1]
    time_outside_s: float
    longest_excursion_s: float
    max_error_kmh: float
    n_excursions: int

    def as_dict(self) -> dict:
        return dict(self.__dict__)


def trace_tolerance(v_mps: np.ndarray, v_ref_mps: np.ndarray, dt_s: float, tolerance_kmh: float = 2.0) -> TraceTolerance:
    """Where |v − v_ref| > tolerance (UN R83: ±2 km/h) on a uniform grid.

    A sample outside counts dt_s; an excursion is a run of consecutive samples outside,
    its length the number of samples · dt_s.

    >>> tt = trace_tolerance(np.array([0, 1, 1, 0, 1.0]), np.zeros(5), 1.0, 2.0)
    >>> tt.share_outside, tt.longest_excursion_s, tt.n_excursions
    (0.6, 2.0, 2)
    """
    err = (np.asarray(v_mps) - np.asarray(v_ref_mps)) * 3.6
    out = np.abs(err) > tolerance_kmh
    longest, n_exc = 0.0, 0
    if out.any():
        edges = np.diff(np.r_[0, out.astype(np.int8), 0])
        starts, ends = np.where(edges == 1)[0], np.where(edges == -1)[0]
        longest = float((ends - starts).max() * dt_s)
        n_exc = int(starts.size)
    return TraceTolerance(tolerance_kmh, float(out.mean()) if out.size else float("nan"),
                          float(out.sum() * dt_s), longest,
                          float(np.abs(err).max()) if err.size else float("nan"), n_exc)
