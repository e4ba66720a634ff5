"""Point-wise deviations and the per-signal statistics: RMSE, correlation, lag."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .normalise import normalisation_reference


def absolute_deviation(sim: np.ndarray, meas: np.ndarray) -> np.ndarray:
    """sim(t) − meas(t) [unit of the signal]."""
    return np.asarray(sim, dtype=np.float64) - np.asarray(meas, dtype=np.float64)


def relative_deviation_pct(sim: np.ndarray, meas: np.ndarray, ref: float | None = None) -> np.ndarray:
    """(sim(t) − meas(t)) / ref · 100 [%], ref = the eq 4.1–4.4 reference of the measurement.

    This is sim_rel − meas_rel of the normalised profiles; dividing by the point value
    instead would blow up wherever the measurement crosses zero.
    """
    ref = normalisation_reference(meas) if ref is None else ref
    if ref == 0.0:
        return np.full(np.shape(meas), np.nan)
    return absolute_deviation(sim, meas) / ref * 100.0


def rmse(sim: np.ndarray, meas: np.ndarray) -> float:
    """Root-mean-square error √mean((sim − meas)²) [unit]."""
    d = absolute_deviation(sim, meas)
    return float(np.sqrt(np.mean(d * d)))


def correlation(sim: np.ndarray, meas: np.ndarray) -> float:
    """Pearson correlation coefficient; NaN when either profile is constant."""
    s = np.asarray(sim, dtype=np.float64) - np.mean(sim)
    m = np.asarray(meas, dtype=np.float64) - np.mean(meas)
    den = np.sqrt(np.dot(s, s) * np.dot(m, m))
    if den <= 1e-300 or not np.isfinite(den):
        return float("nan")
    return float(np.dot(s, m) / den)


def estimate_lag_s(sim: np.ndarray, meas: np.ndarray, dt_s: float, max_lag_s: float = 2.0) -> float:
    """Delay of the measurement behind the simulation that maximises their correlation [s].

    meas(t) ≈ sim(t − lag): a sensor that lags by τ gives lag = +τ. For every shift k
    with |k·dt| ≤ max_lag_s, the Pearson coefficient of the overlapping parts
    sim[0 : n−k] and meas[k : n] (k ≥ 0; mirrored for k < 0) is evaluated — the cross sums
    by FFT, the segment sums by cumulative sums — and the best shift returned; the
    resolution is the grid step. NaN for constant profiles.
    """
    s = np.asarray(sim, dtype=np.float64)
    m = np.asarray(meas, dtype=np.float64)
    n = s.size
    s0, m0 = s - s.mean(), m - m.mean()
    if n < 3 or not (np.any(s0) and np.any(m0)):
        return float("nan")
    L = int(min(round(max_lag_s / dt_s), n // 2))
    nfft = 1 << int(np.ceil(np.log2(2 * n)))
    xc = np.fft.irfft(np.fft.rfft(m0, nfft) * np.conj(np.fft.rfft(s0, nfft)), nfft)
    cs, cs2 = np.r_[0.0, np.cumsum(s0)], np.r_[0.0, np.cumsum(s0 * s0)]
    cm, cm2 = np.r_[0.0, np.cumsum(m0)], np.r_[0.0, np.cumsum(m0 * m0)]
    k = np.arange(-L, L + 1)
    N = n - np.abs(k)
    # overlap: k >= 0 -> s[0:n-k], m[k:n]; k < 0 -> s[-k:n], m[0:n+k]
    s_lo, s_hi = np.where(k >= 0, 0, -k), np.where(k >= 0, n - k, n)
    m_lo, m_hi = np.where(k >= 0, k, 0), np.where(k >= 0, n, n + k)
    Sa, Saa = cs[s_hi] - cs[s_lo], cs2[s_hi] - cs2[s_lo]
    Sb, Sbb = cm[m_hi] - cm[m_lo], cm2[m_hi] - cm2[m_lo]
    Sab = xc[k % nfft]
    var = (Saa - Sa * Sa / N) * (Sbb - Sb * Sb / N)
    r = np.where(var > 1e-300, (Sab - Sa * Sb / N) / np.sqrt(np.maximum(var, 1e-300)), -np.inf)
    if not np.isfinite(r).any():
        return float("nan")
    return float(k[int(np.argmax(r))] * dt_s)


@dataclass
class SignalStats:
    """Deviation statistics of one signal (sim − meas); units of the signal unless stated."""

    signal: str
    unit: str
    reference: float  # eq 4.1–4.4 reference of the measurement
    mean_meas: float
    mean_sim: float
    mean_deviation: float
    mae: float
    max_abs_deviation: float
    rmse: float
    nrmse_pct: float  # RMSE / reference · 100
    correlation: float
    lag_s: float

    def as_dict(self) -> dict:
        return dict(self.__dict__)


def signal_stats(name: str, unit: str, sim: np.ndarray, meas: np.ndarray, dt_s: float,
                 max_lag_s: float = 2.0) -> SignalStats:
    """All per-signal statistics of sim against meas on a common grid."""
    sim = np.asarray(sim, dtype=np.float64)
    meas = np.asarray(meas, dtype=np.float64)
    d = sim - meas
    ref = normalisation_reference(meas)
    e = rmse(sim, meas)
    return SignalStats(
        signal=name, unit=unit, reference=ref,
        mean_meas=float(meas.mean()), mean_sim=float(sim.mean()),
        mean_deviation=float(d.mean()), mae=float(np.abs(d).mean()),
        max_abs_deviation=float(np.abs(d).max()), rmse=e,
        nrmse_pct=e / ref * 100.0 if ref > 0 else float("nan"),
        correlation=correlation(sim, meas),
        lag_s=estimate_lag_s(sim, meas, dt_s, max_lag_s) if max_lag_s > 0 else float("nan"),
    )
