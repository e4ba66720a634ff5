"""RDE trip validity criteria (EU 2017/1151 Annex IIIA as amended, paragraphs 6 and Appendix 7a).

Applied to a 1 Hz speed trace; the samples are split by instantaneous speed into urban
(v ≤ 60 km/h), rural (60 < v ≤ 90 km/h) and motorway (v > 90 km/h). Criteria (``rde``):

- trip duration 90–120 min;
- distance shares urban 29–44 %, rural ≥ 23 %, motorway ≥ 23 %, each part ≥ 16 km;
- urban mean speed (stops included) 15–40 km/h; stops (v < 1 km/h) 6–30 % of urban time;
- motorway: ≥ 5 min above 100 km/h; v ≤ 145 km/h, up to 160 km/h for ≤ 3 % of the
  motorway time;
- per part: (v·a_pos)[95] ≤ 0.136 v̄ + 14.44 m²/s³ for v̄ ≤ 74.6 km/h, else
  ≤ 0.0742 v̄ + 18.966; RPA ≥ −0.0016 v̄ + 0.1755 m/s² for v̄ ≤ 94.05 km/h, else ≥ 0.025.

a_i = (v_{i+1} − v_{i−1}) / (2 · 3.6 · 1 s) [m/s²] (Appendix 7a, central difference);
a_pos are the samples with a > 0.1 m/s²; (v·a_pos)[95] is the 95th percentile of v·a over
those samples, v in m/s; RPA = Σ v·a_pos·Δt / Σ d [m/s²]; v̄ is the part's mean speed.

The ``lab`` kind (a laboratory random cycle of about 20 minutes, like the thesis's
"random cycle aggressive") keeps the shares, speeds and dynamics criteria, asks for
15–25 min and drops the 16 km minima and the 5 min above 100 km/h.
"""

from __future__ import annotations

import json
from dataclasses import asdict, dataclass

import numpy as np

__all__ = ["Criterion", "TripCheck", "check_trip", "va_pos95_limit", "rpa_limit"]

URBAN_MAX_KMH = 60.0
RURAL_MAX_KMH = 90.0
STOP_KMH = 1.0
A_POS_MIN_MPS2 = 0.1


def va_pos95_limit(v_mean_kmh):
    """Upper bound of (v·a_pos)[95] [m²/s³] for a part with mean speed v̄ [km/h].

    >>> round(float(va_pos95_limit(30.0)), 3), round(float(va_pos95_limit(100.0)), 3)
    (18.52, 26.386)
    """
    v = np.asarray(v_mean_kmh, float)
    return np.where(v <= 74.6, 0.136 * v + 14.44, 0.0742 * v + 18.966)


def rpa_limit(v_mean_kmh):
    """Lower bound of the relative positive acceleration RPA [m/s²] for v̄ [km/h].

    >>> round(float(rpa_limit(30.0)), 4), float(rpa_limit(100.0))
    (0.1275, 0.025)
    """
    v = np.asarray(v_mean_kmh, float)
    return np.where(v <= 94.05, -0.0016 * v + 0.1755, 0.025)


@dataclass(frozen=True)
class Criterion:
    """One validity criterion: name, measured value, limits and result."""

    name: str
    value: float
    low: float | None
    high: float | None
    unit: str
    passed: bool


@dataclass(frozen=True)
class TripCheck:
    """All criteria of a trip; ``passed`` if every criterion passed."""

    kind: str
    criteria: tuple[Criterion, ...]
    stats: dict

    @property
    def passed(self) -> bool:
        return all(c.passed for c in self.criteria)

    def failed(self) -> list[Criterion]:
        return [c for c in self.criteria if not c.passed]

    def to_json(self) -> str:
        return json.dumps({"kind": self.kind, "passed": self.passed, "stats": self.stats,
                           "criteria": [asdict(c) for c in self.criteria]}, indent=2)


def _crit(name, value, low, high, unit) -> Criterion:
    ok = bool(np.isfinite(value)) and (low is None or value >= low) and (high is None or value <= high)
    return Criterion(name, float(value), low, high, unit, ok)


def check_trip(v_kmh, kind: str = "rde", dt_s: float = 1.0) -> TripCheck:
    """Check a speed trace against the RDE trip criteria.

    Parameters
    ----------
    v_kmh : array_like
        Vehicle speed at a constant step ``dt_s`` [km/h].
    kind : {"rde", "lab"}
        Criteria set (module docstring).
    dt_s : float
        Sample step [s].

    Returns
    -------
    TripCheck
    """
    if kind not in ("rde", "lab"):
        raise ValueError(f"kind must be 'rde' or 'lab', got {kind!r}")
    v = np.asarray(v_kmh, float)
    vm = v / 3.6
    a = np.gradient(vm, dt_s) if v.size > 2 else np.zeros_like(vm)
    d = vm * dt_s
    parts = {"urban": v <= URBAN_MAX_KMH, "rural": (v > URBAN_MAX_KMH) & (v <= RURAL_MAX_KMH),
             "motorway": v > RURAL_MAX_KMH}
    total_d = float(d.sum())
    duration_min = v.size * dt_s / 60.0
    crits = []
    if kind == "rde":
        crits.append(_crit("duration", duration_min, 90.0, 120.0, "min"))
    else:
        crits.append(_crit("duration", duration_min, 15.0, 25.0, "min"))
    stats: dict = {"duration_min": duration_min, "distance_km": total_d / 1000.0}
    share_limits = {"urban": (29.0, 44.0), "rural": (23.0, None), "motorway": (23.0, None)}
    for name, m in parts.items():
        dist = float(d[m].sum())
        share = 100.0 * dist / total_d if total_d > 0 else 0.0
        lo, hi = share_limits[name]
        crits.append(_crit(f"{name} distance share", share, lo, hi, "%"))
        if kind == "rde":
            crits.append(_crit(f"{name} distance", dist / 1000.0, 16.0, None, "km"))
        n = int(m.sum())
        v_mean = float(v[m].mean()) if n else 0.0
        ap = m & (a > A_POS_MIN_MPS2)
        va = vm[ap] * a[ap]
        va95 = float(np.percentile(va, 95)) if va.size else 0.0
        rpa = float(np.sum(va) * dt_s / dist) if dist > 0 else 0.0
        lim_va = float(va_pos95_limit(v_mean))
        lim_rpa = float(rpa_limit(v_mean))
        crits.append(_crit(f"{name} v*a_pos[95]", va95, None, lim_va, "m2/s3"))
        crits.append(_crit(f"{name} RPA", rpa, lim_rpa, None, "m/s2"))
        stats[name] = {"distance_km": dist / 1000.0, "share_percent": share, "v_mean_kmh": v_mean,
                       "time_s": n * dt_s, "va_pos95_m2_s3": va95, "va_pos95_limit": lim_va,
                       "rpa_m_s2": rpa, "rpa_limit": lim_rpa}
    urban = parts["urban"]
    crits.append(_crit("urban mean speed", stats["urban"]["v_mean_kmh"], 15.0, 40.0, "km/h"))
    stop = 100.0 * float(np.sum(urban & (v < STOP_KMH))) / max(int(urban.sum()), 1)
    crits.append(_crit("urban stop share", stop, 6.0, 30.0, "%"))
    mw = parts["motorway"]
    if kind == "rde":
        crits.append(_crit("motorway time above 100 km/h", float(np.sum(v > 100.0)) * dt_s / 60.0, 5.0, None, "min"))
    crits.append(_crit("maximum speed", float(v.max()), None, 160.0, "km/h"))
    over = 100.0 * float(np.sum(v > 145.0)) / max(int(mw.sum()), 1)
    crits.append(_crit("motorway time above 145 km/h", over, None, 3.0, "%"))
    return TripCheck(kind, tuple(crits), stats)
