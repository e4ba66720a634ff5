"""Gear and clutch per second for manual gearboxes: UN GTR 15 Annex 2.

The procedure of GTR 15 Annex 2 (ECE/TRANS/WP.29/GRPE/2019/2, Amendment 5, with the
gear-shift task force's Amendment 6 proposals), in the reading of the reference
Gearshift Calculation Tool where the text leaves room (noted at each place):

1. Precalculations (§2): n_min_drive per gear and second (§2.(k)), n_95_high and
   n_max1..3 (§2.(g)), v_max per gear and ng_vmax (§2.(i)).
2. Required power P_required,j = (f0·v + f1·v² + f2·v³ + k_r·a·v·TM) / 3600 [kW] with
   k_r = 1.03 (§3.1); engine speeds n_i,j = (n/v)_i · v_j (§3.2); possible gears by
   engine speed (§3.3) and by available power P_wot(n)·(1 − SM − ASM) (§3.4, §3.5);
   the initial gear is the highest possible gear (§3.5).
3. Driveability corrections §4.(a)–(f) applied twice (§5.(a)), with the delayed
   corrections of §4.(b) and §5.(b).

Speeds are in km/h and engine speeds in 1/min here because the regulation's rounding
rules and thresholds are written in those units; powers in kW.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

__all__ = ["Gtr15Inputs", "Gtr15Schedule", "gtr15_gears", "classify_phases", "K_R"]

#: GTR 15 Annex 2 §3.1: factor for the inertial resistances of the drivetrain [-].
K_R = 1.03
#: GTR 15 Annex 2 §2.(k): samples with a ≥ −0.1389 m/s² (0.5 (km/h)/s) belong to the
#: acceleration/constant speed phases for n_min_drive_up/down [m/s²].
A_UP_MIN_MPS2 = -0.1389
#: GTR 15 Annex 2 §3.2: below 1 km/h the vehicle is standing still [km/h].
V_STANDSTILL_KMH = 1.0

# phase codes (GTR 15 Annex 2 §4 phase definitions)
TOO_SHORT, STANDSTILL, ACCEL, ACCEL_FROM_STOP, DECEL, DECEL_TO_STOP, CONSTANT = range(7)


def _round_half_up(x: float) -> float:
    """GTR 15 §7 rounding (half away from zero) to an integer."""
    return float(np.floor(x + 0.5))


@dataclass(frozen=True)
class Gtr15Inputs:
    """Vehicle data GTR 15 Annex 2 §2 needs (units as the regulation writes them).

    Parameters
    ----------
    p_rated_kW : float
        Rated power P_rated [kW] (§2.(a)).
    n_rated_rpm : float
        Rated engine speed n_rated [1/min] (§2.(b)).
    n_idle_rpm : float
        Idling speed n_idle [1/min] (§2.(c)).
    ndv : array_like
        (n/v)_i per forward gear, gear 1 first [1/min per km/h] (§2.(e)).
    f0_N, f1_N_per_kmh, f2_N_per_kmh2 : float
        Road load coefficients [N], [N/(km/h)], [N/(km/h)²] (§2.(f)).
    test_mass_kg : float
        Test mass TM [kg] (§2.(l)).
    full_load_n_rpm, full_load_p_kW : array_like
        Full-load power curve P_wot(n) [1/min], [kW] (§2.(h)).
    asm_percent : array_like or None
        Additional safety margin per curve point [%] (§3.4), default 0.
    safety_margin : float
        SM [-] (§3.4: 0.10).
    n_min_drive_* : float
        Manufacturer's higher n_min_drive values [1/min]; 0 = the regulation's default
        (§2.(k)): ``1`` gear 1, ``12`` 1→2 transitions, ``2d`` gear 2 in decelerations to
        standstill, ``2`` gear 2 otherwise, ``set`` gears > 2, ``up``/``down`` gears > 2
        in acceleration/deceleration samples, ``up_start``/``down_start`` for t ≤
        ``t_start_phase_s``.
    t_start_phase_s : float
        t_start_phase [s]; < 0 = none (§2.(k)).
    suppress_gear0_downshifts : bool
        The "suppress gear 0 during downshifts" option of §4.(f) and §5.(b).
    """

    p_rated_kW: float
    n_rated_rpm: float
    n_idle_rpm: float
    ndv: tuple[float, ...]
    f0_N: float
    f1_N_per_kmh: float
    f2_N_per_kmh2: float
    test_mass_kg: float
    full_load_n_rpm: tuple[float, ...]
    full_load_p_kW: tuple[float, ...]
    asm_percent: tuple[float, ...] | None = None
    safety_margin: float = 0.10
    n_min_drive_1_rpm: float = 0.0
    n_min_drive_12_rpm: float = 0.0
    n_min_drive_2d_rpm: float = 0.0
    n_min_drive_2_rpm: float = 0.0
    n_min_drive_set_rpm: float = 0.0
    n_min_drive_up_rpm: float = 0.0
    n_min_drive_down_rpm: float = 0.0
    n_min_drive_up_start_rpm: float = 0.0
    n_min_drive_down_start_rpm: float = 0.0
    t_start_phase_s: float = -1.0
    suppress_gear0_downshifts: bool = False


@dataclass
class Gtr15Schedule:
    """Result of :func:`gtr15_gears`: gear and clutch per second and the derived values.

    Attributes
    ----------
    gear : numpy.ndarray of int
        Gear per second [-], 0 = neutral.
    clutch_disengaged : numpy.ndarray of bool
        Clutch disengaged (pedal down) per second.
    clutch_undefined : numpy.ndarray of bool
        Clutch "undefined" per second (§3.3: slipping, between engaged and disengaged).
    n_max1_rpm, n_max2_rpm, n_max3_rpm, n_max_rpm : float
        §2.(g) [1/min].
    v_max_vehicle_kmh : float
        §2.(i) [km/h].
    ng_vmax : int
        Gear in which v_max is reached [-] (§2.(i)).
    n_min_drive_rpm : dict
        The n_min_drive values used [1/min] (§2.(k)).
    average_gear : float
        Mean gear for v ≥ 1 km/h, 4 decimals (§5.(c)).
    """

    gear: np.ndarray
    clutch_disengaged: np.ndarray
    clutch_undefined: np.ndarray
    n_max1_rpm: float
    n_max2_rpm: float
    n_max3_rpm: float
    n_max_rpm: float
    v_max_vehicle_kmh: float
    ng_vmax: int
    n_min_drive_rpm: dict = field(default_factory=dict)
    average_gear: float = 0.0


# --------------------------------------------------------------------------- helpers
def _prev(x: np.ndarray, fill: float = np.nan) -> np.ndarray:
    out = np.empty_like(x)
    out[0] = fill
    out[1:] = x[:-1]
    return out


def _next(x: np.ndarray, fill: float = np.nan) -> np.ndarray:
    out = np.empty_like(x)
    out[-1] = fill
    out[:-1] = x[1:]
    return out


def _cummin_nan(a: np.ndarray) -> np.ndarray:
    """Running minimum that skips NaN (NaN until the first number)."""
    out = np.fmin.accumulate(a)
    return out


def _rev_cummin_nan(a: np.ndarray) -> np.ndarray:
    return _cummin_nan(a[::-1])[::-1]


# --------------------------------------------------------------------------- phases
@dataclass
class _Phases:
    code: np.ndarray          # per sample phase code
    starts: np.ndarray
    ends: np.ndarray
    values: np.ndarray        # per phase code
    raw_accel: np.ndarray     # per sample: rising, any duration

    def spans(self, *codes: int) -> list[np.ndarray]:
        sel = np.isin(self.values, codes)
        return [np.arange(s, e + 1) for s, e in zip(self.starts[sel], self.ends[sel])]


def classify_phases(v_kmh: np.ndarray) -> _Phases:
    """Standstill, acceleration, deceleration and constant-speed phases (Annex 2 §4).

    A sample belongs to an acceleration (deceleration) if v ≥ 1 km/h and the next sample
    is faster (not faster), to a constant-speed phase if the next sample has the same
    speed; v < 1 km/h is standstill. Phases of 2 s or less that are not constant-speed
    phases count as none (§4: "a time period of more than 2 seconds"); an acceleration
    after a standstill is an acceleration from standstill, a deceleration before one a
    deceleration to standstill.
    """
    v = np.asarray(v_kmh, float)
    n = v.size
    code = np.zeros(n, int)
    dv_next = np.zeros(n)
    dv_next[:-1] = v[1:] - v[:-1]
    has_next = np.arange(n) < n - 1
    moving = v >= V_STANDSTILL_KMH
    code[v < V_STANDSTILL_KMH] = STANDSTILL
    code[moving & has_next & (dv_next > 0)] = ACCEL
    code[moving & has_next & (dv_next <= 0)] = DECEL
    code[moving & has_next & (dv_next == 0)] = CONSTANT
    raw_accel = code == ACCEL

    ends = np.append(np.flatnonzero(code[:-1] != code[1:]), n - 1)
    lengths = np.diff(np.insert(ends, 0, 0))  # the reference tool counts the first phase one short
    values = code[ends].copy()
    prev_vals = np.insert(values[:-1], 0, 0)
    next_vals = np.append(values[1:], 0)
    values[(values == ACCEL) & (prev_vals == STANDSTILL)] = ACCEL_FROM_STOP
    values[(values == DECEL) & (next_vals == STANDSTILL)] = DECEL_TO_STOP
    values[(lengths <= 2) & (values != CONSTANT)] = TOO_SHORT
    starts = np.insert(ends[:-1] + 1, 0, 0)
    per_sample = np.repeat(values, ends - starts + 1)
    return _Phases(per_sample, starts, ends, values, raw_accel)


# --------------------------------------------------------------------------- §2
def _n_95_high(n: np.ndarray, p: np.ndarray) -> float:
    """§2.(g): highest engine speed where 95 % of the rated power is reached [1/min]."""
    p95 = 0.95 * p.max()
    if p[-1] >= p95:
        return float(n[-1])
    above = (p >= p95).astype(int)
    k = int(np.flatnonzero(np.diff(above) != 0).max())
    return float(n[k] + (p95 - p[k]) / (p[k + 1] - p[k]) * (n[k + 1] - n[k]))


def _v_max_per_gear(inp: Gtr15Inputs, n: np.ndarray, p: np.ndarray, ndv: np.ndarray) -> np.ndarray:
    """§2.(i): speed where the road load equals 90 % of P_wot in each gear [km/h].

    Evaluated on a 0.1 km/h grid (the regulation's one-decimal rounding); where the
    full-load curve ends before the intersection, the speed at the curve's end.
    """
    v = np.round(np.arange(1, 5001) * 0.1, 1)
    p_road = np.round((inp.f0_N * v + inp.f1_N_per_kmh * v**2 + inp.f2_N_per_kmh2 * v**3) / 3600.0, 4)
    out = np.full(ndv.size, np.nan)
    for g, r in enumerate(ndv):
        p_av = 0.9 * np.interp(v * r, n, p, left=np.nan, right=np.nan)
        ok = p_road < p_av  # NaN -> False
        ok_next = np.append(ok[1:], False)
        flips = np.flatnonzero(ok != ok_next)
        if flips.size:
            out[g] = v[flips.max()]
    return out


# --------------------------------------------------------------------------- main
def gtr15_gears(v_kmh, inp: Gtr15Inputs) -> Gtr15Schedule:
    """Gear and clutch per second of a 1 Hz speed trace by UN GTR 15 Annex 2.

    Parameters
    ----------
    v_kmh : array_like
        Vehicle speed at t = 0, 1, 2, … s [km/h] (the downscaled/capped trace of
        Annex 1 where applicable).
    inp : Gtr15Inputs
        Vehicle data (Annex 2 §2).

    Returns
    -------
    Gtr15Schedule
        Gear (0 = neutral) and clutch state per second, n_max, v_max, n_min_drive.

    Examples
    --------
    >>> import numpy as np
    >>> inp = Gtr15Inputs(p_rated_kW=100, n_rated_rpm=5000, n_idle_rpm=800,
    ...     ndv=(120.0, 70.0, 45.0, 35.0, 28.0), f0_N=150, f1_N_per_kmh=0.5,
    ...     f2_N_per_kmh2=0.035, test_mass_kg=1400,
    ...     full_load_n_rpm=(800, 2000, 5000, 6000), full_load_p_kW=(15, 60, 100, 90))
    >>> v = np.r_[np.zeros(5), np.arange(1.0, 51.0, 1.0), np.full(10, 50.0), np.arange(49.0, -1, -1.0), np.zeros(5)]
    >>> s = gtr15_gears(v, inp)
    >>> int(s.gear[0]), int(s.gear[6]), int(s.gear[60])
    (0, 1, 5)
    """
    v = np.round(np.asarray(v_kmh, dtype=float), 4)
    T = v.size
    ndv = np.asarray(inp.ndv, float)
    NG = ndv.size
    fl_n = np.asarray(inp.full_load_n_rpm, float)
    fl_p = np.asarray(inp.full_load_p_kW, float)
    asm = np.zeros_like(fl_p) if inp.asm_percent is None else np.asarray(inp.asm_percent, float)
    n_idle = float(inp.n_idle_rpm)
    t = np.arange(T, dtype=float)

    ph = classify_phases(v)
    standstill = ph.code == STANDSTILL
    in_accel = np.isin(ph.code, (ACCEL, ACCEL_FROM_STOP))
    in_decel = np.isin(ph.code, (DECEL, DECEL_TO_STOP))
    in_decel_stop = ph.code == DECEL_TO_STOP
    in_const = ph.code == CONSTANT

    # §2.(k) n_min_drive, rounded to integers (§7)
    n_min1 = _round_half_up(max(n_idle, inp.n_min_drive_1_rpm))
    n_min12 = _round_half_up(max(float(np.round(1.15 * n_idle)), inp.n_min_drive_12_rpm))
    n_min2d = _round_half_up(max(n_idle, inp.n_min_drive_2d_rpm))
    n_min2 = _round_half_up(max(0.9 * n_idle, inp.n_min_drive_2_rpm))
    n_set_calc = n_idle + 0.125 * (inp.n_rated_rpm - n_idle)
    n_min3 = _round_half_up(max(n_set_calc, inp.n_min_drive_set_rpm))
    a = np.round(np.append(np.diff(v) / 3.6, 0.0), 4)
    n_min = np.empty((T, NG))
    n_min[:, 0] = n_min1
    if NG > 1:
        n_min[:, 1] = np.where(in_decel_stop, n_min2d, n_min2)
    if NG > 2:
        up = a >= A_UP_MIN_MPS2
        start = t <= inp.t_start_phase_s
        col = np.full(T, n_min3)
        col[up] = np.maximum(col[up], inp.n_min_drive_up_rpm)
        col[~up] = np.maximum(col[~up], inp.n_min_drive_down_rpm)
        col[up & start] = np.maximum(col[up & start], inp.n_min_drive_up_start_rpm)
        col[~up & start] = np.maximum(col[~up & start], inp.n_min_drive_down_start_rpm)
        n_min[:, 2:] = np.rint(col)[:, None]

    # §2.(g), §2.(i)
    n_max1 = _n_95_high(fl_n, fl_p)
    vmax_g = _v_max_per_gear(inp, fl_n, fl_p, ndv)
    ig_vmax = 0
    v_max_vehicle = float("nan")
    for g in range(NG - 1, 0, -1):
        if np.isfinite(vmax_g[g]) and np.isfinite(vmax_g[g - 1]) and vmax_g[g] >= vmax_g[g - 1]:
            ig_vmax, v_max_vehicle = g, float(vmax_g[g])
            break
    else:
        ig_vmax, v_max_vehicle = int(np.nanargmax(vmax_g)), float(np.nanmax(vmax_g))
    n_max2 = float(ndv[ig_vmax] * v.max())
    n_max3 = float(ndv[ig_vmax] * v_max_vehicle)
    n_max = max(n_max1, n_max2, n_max3)

    # §3.1 required power
    p_req = (inp.f0_N * v + inp.f1_N_per_kmh * v**2 + inp.f2_N_per_kmh2 * v**3
             + K_R * a * v * inp.test_mass_kg) / 3600.0

    # §3.2 engine speeds
    n_req0 = v[:, None] * ndv[None, :]
    n_req = n_req0.copy()
    n_req[standstill] = n_idle
    poss_speed = np.full((T, NG), np.nan)
    poss_speed[standstill] = 0.0
    clutch_dis = np.zeros(T, bool)

    # §3.2: first gear 1 s before an acceleration from standstill, clutch disengaged
    acc_stop_starts = ph.starts[ph.values == ACCEL_FROM_STOP]
    for s in acc_stop_starts:
        b = s - 1
        while b >= 3 and a[b] > 0:
            b -= 1
        poss_speed[b:s, 0] = 1.0
        clutch_dis[b:s] = True

    # §3.3 (a), (b), (c)
    moving = ~standstill
    for g in range(NG):
        limit = n_max1 if g < ig_vmax else n_max2
        ok = moving & (n_min[:, g] <= n_req[:, g]) & (n_req[:, g] <= limit)
        poss_speed[ok, g] = 1.0
    poss_speed[moving & (n_req[:, 0] < n_min[:, 0]), 0] = 1.0

    # §3.3 clutch rules and engine-speed floor
    dv = np.diff(np.append(v, 0.0))
    any_still = v < V_STANDSTILL_KMH
    any_dec = (dv <= -0.001) & ~any_still
    any_acc = (dv >= 0.001) & ~any_still
    any_const = ~(any_still | any_dec | any_acc)
    clutch_dis_g = np.zeros((T, NG), bool)
    clutch_und_g = np.zeros((T, NG), bool)
    low_dec = any_dec[:, None] & (n_req < n_idle)
    clutch_dis_g |= low_dec
    n_req[low_dec] = n_idle
    n_floor = max(1.15 * n_idle, fl_n[0])
    low_acc = (any_acc | any_const)[:, None] & (n_req < n_floor)
    clutch_dis_g |= low_acc
    clutch_und_g |= low_acc
    for g in range(NG):
        m = low_acc[:, g]
        if m.any():
            n_req[m, g] = max(1.15 * n_idle, float(n_req[m, g].max()))
    g1_raised = (n_req0[:, 0] < n_req[:, 0]) & ~standstill & ~in_decel_stop
    clutch_dis_g[g1_raised, 0] = True
    clutch_und_g[g1_raised & ~any_dec, 0] = True

    # §3.4 available power
    p_av_curve = fl_p * (1.0 - (inp.safety_margin * 100.0 + asm) / 100.0)
    if NG > 1:
        col = n_req[:, 1]
        col[col < n_idle] = n_idle
    n_eval = np.maximum(n_req, fl_n[0])
    p_av = np.empty((T, NG))
    slope_hi = (p_av_curve[-1] - p_av_curve[-2]) / (fl_n[-1] - fl_n[-2])
    for g in range(NG):
        x = n_eval[:, g]
        y = np.interp(x, fl_n, p_av_curve)
        if g < 2:
            y[x > fl_n[-1]] = np.nan
        else:
            hi = x > fl_n[-1]
            y[hi] = p_av_curve[-1] + slope_hi * (x[hi] - fl_n[-1])
        p_av[:, g] = y

    # §3.5 possible gears by power (gears > 2); the gear with the most power among the
    # speed-possible ones stays possible (reference tool)
    poss_power = np.full((T, NG), np.nan)
    poss_power[:, :min(2, NG)] = 1.0
    for g in range(2, NG):
        poss_power[p_av[:, g] >= p_req, g] = 1.0
    K = p_av * poss_speed
    K[np.isnan(K)] = -1.0
    best = NG - 1 - np.argmax(K[:, ::-1], axis=1)
    poss_power[np.arange(T), best] = 1.0

    poss = poss_speed.copy()
    poss[moving] = poss[moving] * poss_power[moving]
    poss = poss * np.arange(1, NG + 1)[None, :]
    Kg = np.where(np.isnan(poss), -2.0, poss)
    gear = Kg.max(axis=1)
    gear[gear < 0] = 0.0
    gear[acc_stop_starts] = 1.0
    with np.errstate(invalid="ignore"):
        g_min = np.nanmin(np.where(np.isnan(poss), np.inf, poss), axis=1)
        g_min[np.isinf(g_min)] = np.nan
        g_maxp = np.nanmax(np.where(np.isnan(poss), -np.inf, poss), axis=1)
        g_maxp[np.isinf(g_maxp)] = np.nan

    # §3.5: from standstill only first gear, until second gear is used
    for s, e in zip(ph.starts[ph.values == ACCEL_FROM_STOP], ph.ends[ph.values == ACCEL_FROM_STOP]):
        seg = gear[s:e + 1]
        k2 = np.flatnonzero(seg == 2)
        if k2.size:
            seg[: k2[0] - 1] = 1.0
    # §2.(k)(2)(i): 1 -> 2 transitions need n ≥ 1.15 n_idle in gear 2
    from_1 = False
    if NG > 1:
        for i in range(T):
            gi = gear[i]
            if gi == 1:
                from_1 = True
            elif gi == 2:
                if from_1 and n_req0[i, 1] < n_min12 and poss[i, 0] == 1:
                    gear[i] = 1.0
                else:
                    from_1 = False
            else:
                from_1 = False

    ctx = _Ctx(ph, in_accel, in_decel, in_decel_stop, in_const, standstill, g_min, g_maxp, v,
               NG, inp.suppress_gear0_downshifts)
    applied_4d = np.zeros(T, bool)
    for _ in range(2):  # §5.(a): the checks are applied twice
        mark_4a = np.zeros(T, bool)
        mark_4d = np.zeros(T, bool)
        _corr_4b(gear, mark_4a, mark_4d, ctx)
        _corr_4a(gear, mark_4a, ctx)
        # delayed part of §4.(b): single-second downshifts in acceleration phases
        nxt = np.stack([np.append(gear[k:], np.full(k, np.nan)) for k in range(1, 7)])
        valid = (np.arange(T)[None, :] + np.arange(1, 7)[:, None]) < T - 1
        higher = np.all(~valid | (nxt > gear[None, :]), axis=0)
        m4s = mark_4a & higher
        idx = np.flatnonzero(m4s)
        idx = idx[idx > 0]
        gear[idx] = gear[idx - 1]
        for gi in np.unique(gear[idx]).astype(int):
            if gi >= 1:
                clutch_dis_g[idx, gi - 1] = False
                clutch_und_g[idx, gi - 1] = False
        for _c in range(2):  # §4.(c) twice
            _corr_4c(gear, g_min)
        _corr_4d(gear, applied_4d, ctx)
        # §5.(b): downshift by more than one gear into an acceleration phase
        m4t = mark_4d & (np.append(np.diff(gear), np.nan) < -1)
        idx = np.flatnonzero(m4t)
        if inp.suppress_gear0_downshifts:
            gear[idx] = gear[np.minimum(idx + 1, T - 1)]
        else:
            gear[idx] = 0.0
            clutch_dis[idx] = True
        pg = _prev(gear, 0.0)
        ng_ = _next(gear)
        ng_[-1] = gear[-1]
        idx = np.flatnonzero((gear == 0) & (pg - 1 == ng_) & (ng_ > 0))
        gear[idx] = gear[idx - 1]
        clutch_dis[idx] = False
        _corr_4e(gear, clutch_dis, n_req0, n_idle, ctx)
        _corr_4f(gear, clutch_dis, ctx)

    gi = gear.astype(int)
    clutch_und = np.zeros(T, bool)
    for g in range(1, NG + 1):
        m = gi == g
        clutch_dis |= m & clutch_dis_g[:, g - 1]
        clutch_und |= m & clutch_und_g[:, g - 1]
    drive = ph.code != STANDSTILL
    avg = float(np.round(gear[drive].sum() / max(int(drive.sum()), 1), 4))
    return Gtr15Schedule(
        gear=gi, clutch_disengaged=clutch_dis, clutch_undefined=clutch_und,
        n_max1_rpm=n_max1, n_max2_rpm=n_max2, n_max3_rpm=n_max3, n_max_rpm=n_max,
        v_max_vehicle_kmh=v_max_vehicle, ng_vmax=ig_vmax + 1,
        n_min_drive_rpm={"1": n_min1, "1_to_2": n_min12, "2_decel_to_stop": n_min2d,
                         "2": n_min2, "set": n_min3},
        average_gear=avg,
    )


@dataclass
class _Ctx:
    ph: _Phases
    in_accel: np.ndarray
    in_decel: np.ndarray
    in_decel_stop: np.ndarray
    in_const: np.ndarray
    standstill: np.ndarray
    g_min: np.ndarray
    g_max: np.ndarray
    v: np.ndarray
    NG: int
    supp0: bool


# --------------------------------------------------------------------------- §4.(b)
def _corr_4b(gear, mark_4a, mark_4d, ctx: _Ctx) -> None:
    """§4.(b): downshifts during acceleration phases (one, two and three step)."""
    NG = ctx.NG
    for span in ctx.ph.spans(ACCEL, ACCEL_FROM_STOP):
        g = gear[span].copy()
        gt1 = np.where(g > 1, g, np.nan)
        lim = _rev_cummin_nan(gt1) + 1.0
        g = np.where(np.isnan(lim), g, np.minimum(g, lim))
        # usage of each gear in the trailing 10 s window
        n = g.size
        uses = np.zeros(n)
        for gg in range(1, NG + 1):
            m = (g == gg).astype(float)
            c = np.cumsum(m)
            old = np.concatenate([np.zeros(10), c])[:n]
            uses = np.where(g == gg, c - old, uses)
        twice = np.where((g > 1) & (uses >= 2), g, np.nan)
        lim = _rev_cummin_nan(twice)
        g = np.where(np.isnan(lim), g, np.minimum(g, lim))
        gp = _prev(g, g[0])
        if span[0] > 0:
            gp[0] = gear[span[0] - 1]
        gn = _next(g, g[-1])
        gt1 = np.where(g > 1, g, np.nan)
        mark_4a[span] |= (gt1 < gn) & (gp > gt1)
        gear[span] = g
        s = span[0]
        if s > 0 and gear[s] - gear[s - 1] < -1:
            mark_4d[s - 1] = True


# --------------------------------------------------------------------------- §4.(a)
def _corr_4a(gear, mark_4a, ctx: _Ctx) -> None:
    """§4.(a): one-second upshifts, minimum 2 s per gear in accelerations, no skipping."""
    g_min = ctx.g_min
    acc_any = ctx.ph.raw_accel.astype(float)
    in_acc = ctx.in_accel
    acc_or_const = in_acc | ctx.in_const
    acc_start = np.diff(np.insert(in_acc.astype(int), 0, 0)) == 1
    const = ctx.in_const
    T = gear.size
    more5 = np.ones(T, bool)
    for k in range(6):
        more5 &= np.append(const[k:], np.zeros(k, bool))
    prev_mark = _prev(mark_4a.astype(float), 0.0) == 0
    prev_acc_any = _prev(acc_any, 0.0)
    prevprev_not = _prev(1.0 - prev_acc_any, 0.0)
    g_min_next = _next(g_min)
    prev_acc = _prev(in_acc.astype(float), 0.0) == 1
    with np.errstate(invalid="ignore"):
        for _ in range(2 * T):
            before = gear.copy()
            # one-second peaks n, n+1, n (or n-1): back to n
            d = np.diff(gear)
            dn = np.append(d[1:], np.nan)
            k = np.flatnonzero(((d == 1) & ((dn == -1) | (dn == -2))) | ((d == 2) & (dn == -1))) + 1
            ok = (gear[k] - 1 >= g_min[k]) & (gear[k] - 1 >= 1)
            gear[k[ok]] -= 1
            # a gear used for one second in accelerations/constant speed: hold it 2 s
            for nxt_higher in (True, False):
                gp = _prev(gear)
                gn = _next(gear)
                entry = ((gear == gp) & acc_start) | (gear > gp)
                step = (gear < gn) if nxt_higher else (gear > gn)
                s = acc_or_const & ~np.isnan(gear) & entry & step & (gear >= g_min_next)
                after_down = _prev(gear) >= _prev(_prev(gear))
                if nxt_higher:
                    s = s & ~(_prev(s.astype(float), 0.0) == 1)
                    s = s & after_down
                else:
                    s = s & after_down
                    s = s & ~(_prev(s.astype(float), 0.0) == 1)
                idx = np.flatnonzero(s)
                idx = idx[idx + 1 < T]
                gear[idx + 1] = gear[idx]
            # second second of an acceleration: gear of the first second
            gp = _prev(gear, 0.0)
            gpp = _prev(gp, 0.0)
            m = ((prevprev_not == 1) & (prev_acc_any == 1) & (acc_any == 1) & (gpp >= gp)
                 & (gp + 1 == gear) & (gear - 1 >= g_min) & prev_mark)
            gear[m] -= 1
            # no skipped gears in acceleration phases
            gp = _prev(gear)
            up = np.diff(np.insert(gear, 0, gear[0]))
            m = (gp > 0) & in_acc & (up > 1) & (gear - 1 >= g_min) & prev_mark
            gear[m] -= 1
            # acceleration -> constant speed: two-step upshift only before > 5 s constant
            gp = _prev(gear)
            up = np.diff(np.insert(gear, 0, gear[0]))
            m = ((gp > 1) & prev_acc & const & (((up > 1) & ~more5) | ((up > 2) & more5))
                 & (gear - 1 >= g_min))
            gear[m] -= 1
            if np.array_equal(before, gear, equal_nan=True):
                break


# --------------------------------------------------------------------------- §4.(c)
def _corr_4c(gear, g_min) -> None:
    """§4.(c): a gear used 1-5 s between lower gears is lowered (i-1 ≥ i_min)."""
    g = gear.tolist()
    gm = g_min.tolist()
    n = len(g)
    for b in range(n - 2):
        gb = g[b]
        if gb > 0 and g[b + 1] == gb + 1 and g[b + 2] == g[b + 1]:
            d = b + 2
            i = 0
            while d + i < n and g[d + i] > gb:
                i += 1
            if i <= 4:
                for r in range(b + 1, d + i):
                    g[r] = gb if not (gm[r] > gb) else gm[r]
        elif gb > 0 and g[b + 1] == gb + 2 and g[b + 2] == g[b + 1]:
            d = b + 2
            i = 0
            while d + i <= n - 1 and g[d + i] != gb + 1:
                i += 1
            if i <= 4:
                for r in range(b + 1, d + i):
                    g[r] = gb + 1 if not (gm[r] > gb + 1) else gm[r]
    gear[:] = g


# --------------------------------------------------------------------------- §4.(d)
def _corr_4d(gear, applied, ctx: _Ctx) -> None:
    """§4.(d): no upshift within, nor at the transition into, a deceleration phase."""
    T = gear.size
    v = ctx.v
    for span in ctx.ph.spans(DECEL, DECEL_TO_STOP):
        if applied[span].any():
            continue
        s, e = span[0], span[-1]
        g_tr = gear[span[: min(3, span.size)]].max()
        if (s - 1 >= 1 and g_tr > gear[s - 1] > 0 and e + 2 < T
                and (g_tr > gear[e + 1] or g_tr > gear[e + 2] or gear[e + 1] == 0 or gear[e + 2] == 0)):
            step = g_tr - gear[s - 1]
            if step == 1:
                gear[span] = np.minimum(gear[span], gear[s - 1])
                applied[span] = True
            elif 2 <= step <= ctx.NG:
                gear[span] = np.minimum(gear[span], gear[span - 1] + 1)
                applied[span] = True
        ext = span
        if T >= e + 3 and v[e + 1] >= 1 and (abs(v[e + 2] - v[e + 1]) < 0.001 or v[e + 2] - v[e + 1] > 0):
            ext = np.append(span, e + 1)
        g = gear[ext].copy()
        neutral = g == 0
        g[neutral] = ctx.NG
        g = np.minimum.accumulate(g)
        g[neutral] = 0
        gear[ext] = g


# --------------------------------------------------------------------------- §4.(e)
def _corr_4e(gear, clutch_dis, n_req0, n_idle, ctx: _Ctx) -> None:
    """§4.(e): gear 2 in decelerations; clutch disengaged below 0.9 n_idle (n_idle before a stop)."""
    if ctx.NG < 2:
        return
    code = ctx.ph.code
    low2 = (gear == 2) & (((code == DECEL) & (n_req0[:, 1] < 0.9 * n_idle))
                          | ((code == DECEL_TO_STOP) & (n_req0[:, 1] < n_idle)))
    for span in ctx.ph.spans(DECEL, DECEL_TO_STOP):
        k = span[low2[span]]
        clutch_dis[k] = True
        if k.size:
            tc = int(k.min())
            if tc >= 3 and gear[tc - 1] == 2 and gear[tc - 2] != 2:
                clutch_dis[tc - 1] = True
            if tc >= 3 and gear[tc - 1] == 2 and gear[tc - 2] == 2 and gear[tc - 3] != 2:
                clutch_dis[tc - 1] = True
                clutch_dis[tc - 2] = True


# --------------------------------------------------------------------------- §4.(f)
def _corr_4f(gear, clutch_dis, ctx: _Ctx) -> None:
    """§4.(f): short gear sequences in decelerations -> gear 0; no first gear before a stop."""
    g = gear.tolist()
    cd = clutch_dis.tolist()
    dec = ctx.in_decel.tolist()
    dts = ctx.in_decel_stop.tolist()
    gmax = ctx.g_max.tolist()
    n = len(g)
    still_ext = ctx.standstill.tolist()
    for i in range(n - 2, -1, -1):
        if g[i] == 0 and still_ext[i + 1]:
            still_ext[i] = True
    supp0 = ctx.supp0
    for i in range(n):
        replaced = False
        if (i >= 1 and i + 6 <= n and all(dts[i - 1:i + 6])
                and g[i - 1] > g[i] == g[i + 1] and g[i + 1] > g[i + 2] > g[i + 3] > 1
                and g[i + 4] <= 1 and g[i + 5] <= 1):
            g[i] = g[i + 1] = g[i + 2] = g[i + 3] = 0
        if (i >= 3 and i + 4 <= n and all(dec[i - 3:i + 4]) and g[i - 3] == g[i - 2] == g[i - 1]
                and g[i - 1] != g[i] and g[i] != g[i + 1] and g[i + 1] == g[i + 2] == g[i + 3]):
            # one second between two sequences of >= 3 s
            g[i] = 0
            cd[i] = True
            replaced = True
        elif (i >= 3 and i + 5 <= n and all(dec[i - 3:i + 5]) and g[i - 3] == g[i - 2] == g[i - 1]
              and g[i - 1] != g[i] and g[i] == g[i + 1] and g[i + 1] != g[i + 2] and g[i + 2] > 0
              and g[i + 2] == g[i + 3] == g[i + 4]):
            # two seconds between two sequences of >= 3 s: 0, then the following gear
            g[i] = 0
            cd[i] = True
            g[i + 1] = g[i + 2]
            replaced = True
        elif (i >= 3 and i + 3 <= n and dec[i - 1] and dec[i] and g[i - 3] == g[i - 2] == g[i - 1]
              and g[i - 1] - 1 == g[i]
              and ((g[i] == g[i + 1] and g[i + 1] - 1 == g[i + 2]) or (g[i] - 1 == g[i + 1] and g[i + 1] == g[i + 2]))
              and g[i + 2] > 0):
            # i, i, i, i-1, i-1, i-2 / i, i, i, i-1, i-2, i-2 -> i, i, i, 0, i-2, i-2
            g[i] = 0
            cd[i] = True
            g[i + 1] = g[i + 2]
            replaced = True
        elif (i >= 3 and i + 3 <= n and dec[i - 1] and dec[i] and g[i - 3] == g[i - 2] == g[i - 1]
              and (g[i - 1] - 1 == g[i] or g[i - 1] - 2 == g[i])
              and g[i] >= g[i + 1] >= g[i + 2] and g[i + 2] + 3 <= g[i - 1] and g[i + 2] > 0):
            # i, i, i, i-1, i-2, i-3 and the like -> i, i, i, 0, i-3, i-3
            g[i] = 0
            cd[i] = True
            g[i + 1] = g[i + 2]
            replaced = True
        if replaced and i >= 1 and i + 4 < n and g[i] == 0 and g[i - 1] > g[i + 1] + 1 and g[i + 1] == g[i + 2] and g[i + 4] > 0:
            # second step for extreme transmissions: j, 0, i, i, i-1 (or i-2), k
            for drop in (1, 2):
                if g[i + 2] - drop == g[i + 3] and g[i + 3] >= g[i + 4]:
                    if g[i + 3] + 2 >= gmax[i + 1]:
                        g[i + 1] = g[i + 2] = g[i + 3]
                    else:
                        g[i + 1] = 0
                        cd[i + 1] = True
                        g[i + 2] = g[i + 3] = g[i + 4]
                    break
        if replaced and supp0 and i >= 2 and i + 1 <= n - 1 and g[i - 1] - 3 <= g[i + 1]:
            g[i] = g[i + 1]
            cd[i] = False
        # last gear before a stop used for 1 or 2 s -> neutral, clutch engaged
        if (i >= 2 and i + 1 <= n - 1 and dts[i - 1] and dts[i] and still_ext[i + 1] and g[i] > 0
                and g[i - 1] != g[i] and g[i] != g[i + 1]):
            g[i] = 0
            cd[i] = False
        elif (i >= 2 and i + 2 <= n - 1 and dts[i - 1] and dts[i] and dts[i + 1] and still_ext[i + 2]
              and g[i] > 0 and g[i - 1] != g[i] and g[i] == g[i + 1] and g[i + 1] != g[i + 2]):
            g[i] = g[i + 1] = 0
            cd[i] = cd[i + 1] = False
    ga = np.asarray(g, float)
    cda = np.asarray(cd, bool)
    dts_a = ctx.in_decel_stop
    dts_prev = _prev(dts_a.astype(float), 0.0) == 1
    # no downshift to first gear in a deceleration to stop: neutral instead
    ga[dts_prev & dts_a & (ga == 1)] = 0
    gp = _prev(ga, 0.0)
    m = ~dts_prev & (gp != 1) & dts_a & (ga == 1) & ~cda
    ga[m] = 0
    cda[m] = True
    # a disengaged gear 0 directly before an engaged one: engage already
    m = (dts_a & _next(dts_a.astype(float), 0.0).astype(bool) & (ga == 0) & (_next(ga, 0.0) == 0)
         & cda & ~_next(cda.astype(float), 0.0).astype(bool))
    cda[m] = False
    gear[:] = ga
    clutch_dis[:] = cda
