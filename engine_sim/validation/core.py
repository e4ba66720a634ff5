"""One validation: simulated against measured signals on a common grid, all metrics and checks."""

from __future__ import annotations

import re
from dataclasses import dataclass, field

import numpy as np

from .cumulative import cumulative, end_value_error_pct, running_relative_deviation_pct
from .deviation import SignalStats, signal_stats
from .j2951 import J2951Indices, RoadLoad, j2951_indices
from .thresholds import Check, Thresholds, check_max, check_min, check_range
from .trace import TraceTolerance, trace_tolerance
from .windows import fixed_windows, window_stats

_FLOW = re.compile(r"^m_dot_(.+)_kg_s$")
#: signals never compared point-wise (the grid itself, cumulative energy bookkeeping)
_SKIP = re.compile(r"^(time_s|t_s|energy_.*)$")


@dataclass
class CumulativeProfile:
    name: str
    sim_kg: np.ndarray
    meas_kg: np.ndarray
    running_pct: np.ndarray
    end_error_pct: float
    source: str  # which flow signals it integrates

    def summary(self) -> dict:
        return {"profile": self.name, "source": self.source, "sim_end_kg": float(self.sim_kg[-1]),
                "meas_end_kg": float(self.meas_kg[-1]), "end_error_pct": self.end_error_pct,
                "max_abs_running_pct": float(np.nanmax(np.abs(self.running_pct))) if self.running_pct.size else float("nan")}


@dataclass
class ValidationResult:
    """Everything a validation computed; :mod:`.report` writes it out."""

    mode: str
    t_s: np.ndarray
    sim: dict[str, np.ndarray]
    meas: dict[str, np.ndarray]
    units: dict[str, str]
    stats: dict[str, SignalStats]
    cumulative: dict[str, CumulativeProfile]
    trace: dict[str, TraceTolerance]
    j2951: dict[str, J2951Indices]
    windows: dict[str, list[dict]]
    checks: list[Check]
    v_target: np.ndarray | None = None
    tolerance_kmh: float = 2.0
    info: dict = field(default_factory=dict)
    notes: list[str] = field(default_factory=list)

    @property
    def n_failed(self) -> int:
        return sum(1 for c in self.checks if c.passed is False)

    @property
    def n_checked(self) -> int:
        return sum(1 for c in self.checks if c.passed is not None)

    @property
    def passed(self) -> bool:
        return self.n_failed == 0


def compute_validation(mode: str, t_s: np.ndarray, sim: dict[str, np.ndarray], units: dict[str, str],
                       meas: dict[str, np.ndarray], thresholds: Thresholds, *, dt_s: float,
                       v_target: np.ndarray | None = None, road_load: RoadLoad | None = None,
                       co2_per_fuel: float | None = None, phases: list[tuple[str, float, float]] | None = None,
                       info: dict | None = None, notes: list[str] | None = None) -> ValidationResult:
    """Compare ``sim`` with ``meas`` (both on ``t_s``) and evaluate ``thresholds``.

    Parameters
    ----------
    t_s : common grid [s], uniform with step dt_s
    sim, meas : signal name -> values in the SI unit of ``units``
    v_target : target speed of the cycle on the grid [m/s] (trace tolerance, J2951)
    road_load : road load and test mass for J2951
    co2_per_fuel : kg CO2 per kg fuel (carbon balance) for a CO2 profile when no CO2 flow is mapped
    phases : statistics windows (name, start, end) [s]; default thresholds.window_s or the whole span
    """
    names = [n for n in sim if n in meas and not _SKIP.match(n)]
    sim_c = {n: np.asarray(sim[n], dtype=np.float64) for n in names}
    meas_c = {n: np.asarray(meas[n], dtype=np.float64) for n in names}
    stats = {n: signal_stats(n, units.get(n, ""), sim_c[n], meas_c[n], dt_s, thresholds.max_lag_s) for n in names}

    cum: dict[str, CumulativeProfile] = {}
    for n in names:
        m = _FLOW.match(n)
        if m:
            cs, cm = cumulative(sim_c[n], dt_s), cumulative(meas_c[n], dt_s)
            cum[m.group(1)] = CumulativeProfile(m.group(1), cs, cm, running_relative_deviation_pct(cs, cm),
                                                end_value_error_pct(cs, cm), n)
    if "CO2" not in cum and "fuel" in cum and co2_per_fuel:
        f = cum["fuel"]
        cs, cm = f.sim_kg * co2_per_fuel, f.meas_kg * co2_per_fuel
        cum["CO2"] = CumulativeProfile("CO2", cs, cm, running_relative_deviation_pct(cs, cm),
                                       end_value_error_pct(cs, cm), "m_dot_fuel_kg_s × carbon balance")

    tol = thresholds.trace.tolerance_kmh
    trace: dict[str, TraceTolerance] = {}
    j2951: dict[str, J2951Indices] = {}
    if "v_vehicle_mps" in names:
        trace["simulated vs measured"] = trace_tolerance(sim_c["v_vehicle_mps"], meas_c["v_vehicle_mps"], dt_s, tol)
    if v_target is not None:
        for label, src in (("simulated", sim), ("measured", meas)):
            if "v_vehicle_mps" in src:
                v = np.asarray(src["v_vehicle_mps"], dtype=np.float64)
                trace[f"{label} vs target"] = trace_tolerance(v, v_target, dt_s, tol)
                if road_load is not None and t_s.size > 10:
                    j2951[label] = j2951_indices(t_s, v, v_target, road_load)

    if phases is None:
        phases = (fixed_windows(float(t_s[0]), float(t_s[-1]), thresholds.window_s) if thresholds.window_s
                  else [("all", float(t_s[0]), float(t_s[-1]))])
    windows = {n: window_stats(t_s, sim_c[n], meas_c[n], phases) for n in names}

    checks = _checks(thresholds, stats, cum, trace, j2951)
    return ValidationResult(mode, np.asarray(t_s), sim_c, meas_c, {n: units.get(n, "") for n in names}, stats, cum,
                            trace, j2951, windows, checks, v_target, tol, dict(info or {}), list(notes or []))


def _checks(th: Thresholds, stats, cum, trace, j2951) -> list[Check]:
    out: list[Check] = []
    for n, s in stats.items():
        lim = th.signal_limits(n)
        constant = not np.isfinite(s.correlation)
        rows = [
            ("rmse", s.rmse, s.unit, check_max(s.rmse, lim.rmse_max)),
            ("nrmse_pct", s.nrmse_pct, "%", check_max(s.nrmse_pct, lim.nrmse_pct_max)),
            ("mae", s.mae, s.unit, check_max(s.mae, lim.mae_max)),
            ("max_abs_deviation", s.max_abs_deviation, s.unit, check_max(s.max_abs_deviation, lim.max_abs_deviation_max)),
            ("mean_deviation", s.mean_deviation, s.unit, check_max(abs(s.mean_deviation), lim.mean_deviation_abs_max)),
            ("correlation", s.correlation, "1",
             ("n/a (constant profile)", None) if constant else check_min(s.correlation, lim.correlation_min)),
            ("lag_s", s.lag_s, "s",
             ("n/a (constant profile)", None) if constant else check_max(abs(s.lag_s), lim.lag_abs_s_max)),
        ]
        for metric, value, unit, (limit, ok) in rows:
            if metric == "nrmse_pct" and not np.isfinite(value) and s.rmse == 0.0:
                limit, ok = ("n/a (zero reference)", None) if limit else ("", None)
            out.append(Check("signal", n, metric, value, unit, limit, ok))
    for n, c in cum.items():
        lim = th.cumulative_limits(n)
        mx = c.summary()["max_abs_running_pct"]
        out.append(Check("cumulative", n, "end_error_pct", c.end_error_pct, "%",
                         *_abs_max(c.end_error_pct, lim.end_error_pct_max)))
        out.append(Check("cumulative", n, "max_abs_running_deviation_pct", mx, "%",
                         *check_max(mx, lim.running_deviation_pct_max)))
    for label, tt in trace.items():
        # limits apply to the simulated driver against the target; the rest is shown
        applies = label == "simulated vs target"
        out.append(Check("trace", label, "share_outside", tt.share_outside, "1",
                         *(check_max(tt.share_outside, th.trace.share_outside_max) if applies else ("", None))))
        out.append(Check("trace", label, "longest_excursion_s", tt.longest_excursion_s, "s",
                         *(check_max(tt.longest_excursion_s, th.trace.longest_excursion_s_max) if applies else ("", None))))
        out.append(Check("trace", label, "max_error_kmh", tt.max_error_kmh, "km/h", "", None))
    for label, j in j2951.items():
        applies = label == "simulated"
        lim = th.j2951
        for metric in ("ER_pct", "DR_pct", "EER_pct", "ASCR_pct", "IWR_pct"):
            value = getattr(j, metric)
            out.append(Check("j2951", label, metric, value, "%",
                             *(check_range(value, getattr(lim, metric)) if applies else ("", None))))
        out.append(Check("j2951", label, "RMSSE_kmh", j.RMSSE_kmh, "km/h",
                         *(check_max(j.RMSSE_kmh, lim.RMSSE_kmh_max) if applies else ("", None))))
    return out


def _abs_max(value: float, limit: float | None) -> tuple[str, bool | None]:
    if limit is None:
        return "", None
    return f"|x| <= {limit:g}", bool(value == value and abs(value) <= limit)
