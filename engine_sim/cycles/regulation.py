"""Regulation driving cycles (NEDC, WLTC classes 1, 2, 3a, 3b) from the tables the JRC ships.

The speed tables are read from the ``wltp`` package (European Commission JRC, EUPL),
modules ``wltp.cycles.class1``, ``class2``, ``class3`` and ``nedc``, which hold the 1 Hz
tables of the regulations as Python lists. Only these modules are imported (the package's
``__init__`` imports nothing heavy). Nothing here is hand-typed: every table is checked
before use, and a table that fails a check raises :class:`~engine_sim.cycles.cycle.CycleError`.

Sources
-------
- WLTC: UN GTR 15, Annex 1 (cycles §3–6, phase times §3.4, 1 Hz checksums Table A1/13,
  cycle distance §8.3), ECE/TRANS/WP.29/GRPE/2019/2 (Amendment 5).
- NEDC: UN ECE Regulation 83, Annex 4a, Appendix 1 (elementary urban cycle ECE-15,
  195 s, run 4 times, and the extra-urban cycle EUDC, 400 s), with the gears prescribed for
  a manual gearbox.
"""

from __future__ import annotations

import importlib
from importlib.metadata import PackageNotFoundError, version

import numpy as np

from .cycle import KMH_PER_MPS, CycleError, DrivingCycle

__all__ = ["WLTC_CLASSES", "nedc", "wltc"]

#: Phase names of the WLTC, in cycle order.
WLTC_PHASES = ("low", "medium", "high", "extra_high")

#: UN GTR 15 Annex 1 Table A1/13: 1 Hz checksums (sum of the target speeds in km/h) per
#: phase, in cycle order. Class 1 is Low1, Medium1, Low1 (Annex 1 §3.1.1).
WLTC_PHASE_CHECKSUMS_KMH: dict[str, tuple[float, ...]] = {
    "1": (11988.4, 17162.8, 11988.4),
    "2": (11162.2, 17054.3, 24450.6, 28869.8),
    "3a": (11140.3, 16995.7, 25646.0, 29714.9),
    "3b": (11140.3, 17121.2, 25782.2, 29714.9),
}

#: UN GTR 15 Annex 1 Table A1/13: 1 Hz checksum of the whole cycle [km/h].
WLTC_TOTAL_CHECKSUMS_KMH: dict[str, float] = {
    "1": 41139.6,
    "2": 81536.9,
    "3a": 83496.9,
    "3b": 83758.6,
}

#: Where each class lives in the wltp package: (module, function).
_WLTC_TABLES: dict[str, tuple[str, str]] = {
    "1": ("wltp.cycles.class1", "class_data"),
    "2": ("wltp.cycles.class2", "class_data"),
    "3a": ("wltp.cycles.class3", "class_data_a"),  # PMR > 34 W/kg, v_max < 120 km/h
    "3b": ("wltp.cycles.class3", "class_data_b"),  # PMR > 34 W/kg, v_max >= 120 km/h
}

#: WLTC classes available, as accepted by :func:`wltc`.
WLTC_CLASSES: tuple[str, ...] = tuple(_WLTC_TABLES)

#: Checksums are printed with one decimal; a sum within half a unit of it matches.
_CHECKSUM_TOL_KMH = 0.05

#: UN R83 Annex 4a: ECE-15 lasts 195 s and is run 4 times; the EUDC lasts 400 s.
NEDC_ECE_DURATION_S = 195.0
NEDC_EUDC_DURATION_S = 400.0
NEDC_N_SAMPLES = 1180
#: UN R83 Annex 4a: theoretical distance 4 × 1.013 km (ECE-15) + 6.955 km (EUDC).
NEDC_DISTANCE_KM = 4 * 1.013 + 6.955
#: Tolerance on the NEDC distance [km]. The regulation prints the ECE-15 distance rounded
#: to 1.013 km; integrating its own operation table (accelerations, gear changes and
#: decelerations as straight lines) gives 1.0146 km, so the exact trace is about 6 m
#: longer than the printed total. 10 m accepts that and rejects any wrong segment (the
#: shortest steady segment of the EUDC, 10 s at 120 km/h, is 333 m).
NEDC_DISTANCE_TOL_KM = 0.010
#: UN R83 Annex 4a: maximum speed of the EUDC [km/h].
NEDC_V_MAX_KMH = 120.0
#: Highest gear prescribed by UN R83 Annex 4a for a 6-speed manual gearbox [-].
NEDC_TOP_GEAR = 6


def _wltp_version() -> str:
    try:
        return version("wltp")
    except PackageNotFoundError:  # pragma: no cover - the package is a dependency
        return "unknown version"


def _load_table(module_name: str, func_name: str) -> dict:
    try:
        module = importlib.import_module(module_name)
    except ImportError as exc:  # pragma: no cover - the package is a dependency
        raise CycleError(
            f"cannot import {module_name} ({exc}); install the 'wltp' package, which ships "
            "the regulation speed tables"
        ) from exc
    return getattr(module, func_name)()


def _check_sum(what: str, v_kmh: np.ndarray, expected: float, against: str) -> None:
    total = float(np.sum(v_kmh))
    if abs(total - expected) > _CHECKSUM_TOL_KMH:
        raise CycleError(
            f"{what}: checksum mismatch: sum of speeds is {total:.1f} km/h, {against} "
            f"gives {expected:.1f} km/h; the installed speed table is not the regulation's "
            "(reinstall the 'wltp' package)"
        )


def wltc(wltc_class: str) -> DrivingCycle:
    """Worldwide harmonised Light vehicles Test Cycle of a vehicle class.

    The 1 Hz speed table is taken from the ``wltp`` package; sample i is at t = i s
    (GTR 15 tables start at second 0). Before use, the sum of the speeds [km/h] is
    checked against the package's ``checksum`` field and, per phase and in total, against
    UN GTR 15 Annex 1 Table A1/13.

    Class 1 is, as in GTR 15 Annex 1 §3.1.1, Low1 + Medium1 + Low1 (1611 s). The package
    ships the first two phases only (1022 s); the second low phase (Table A1/2b, seconds
    1022–1611) repeats the speeds of Table A1/1 and is appended from it, then checked
    against the class 1 checksums of Table A1/13.

    Parameters
    ----------
    wltc_class : str
        ``"1"``, ``"2"``, ``"3a"`` or ``"3b"`` (GTR 15 Annex 1 §2: class 1 PMR ≤ 22 W/kg,
        class 2 22 < PMR ≤ 34 W/kg, class 3 PMR > 34 W/kg; 3a for v_max < 120 km/h, 3b for
        v_max ≥ 120 km/h).

    Returns
    -------
    DrivingCycle
        Named ``"wltc_<class>"``, speed [m/s] at t = 0, 1, …, 1800 s (1611 s for class 1),
        phases ``low``, ``medium``, ``high``, ``extra_high`` (class 1: ``low``,
        ``medium``, ``low_2``), no prescribed gears (WLTP gears come from GTR 15 Annex 2).

    Raises
    ------
    CycleError
        For an unknown class or a table that fails a checksum.

    Examples
    --------
    >>> c = wltc("3b")
    >>> c.duration_s, round(c.distance_m / 1000, 3), [p[0] for p in c.phases]
    (1800.0, 23.266, ['low', 'medium', 'high', 'extra_high'])
    """
    key = str(wltc_class).lower().removeprefix("class").strip()
    if key not in _WLTC_TABLES:
        raise CycleError(
            f"unknown WLTC class {wltc_class!r}; expected one of {', '.join(WLTC_CLASSES)}"
        )
    module_name, func_name = _WLTC_TABLES[key]
    what = f"{module_name}.{func_name}"
    data = _load_table(module_name, func_name)
    v_kmh = np.asarray(data["cycle"], dtype=np.float64)
    parts = [tuple(int(i) for i in p) for p in data["parts"]]

    _check_sum(what, v_kmh, float(data["checksum"]), "the package's 'checksum' field")
    contiguous = parts[0][0] == 0 and parts[-1][1] == v_kmh.size - 1 and all(
        b[0] == a[1] + 1 for a, b in zip(parts, parts[1:])
    )
    if not contiguous:
        raise CycleError(
            f"{what}: phase sample ranges {parts} do not cover samples 0..{v_kmh.size - 1}"
        )

    note = ""
    names = WLTC_PHASES
    if key == "1":
        names = ("low", "medium", "low_2")
        if len(parts) == 2:
            low_end = parts[0][1]
            v_kmh = np.concatenate([v_kmh, v_kmh[1 : low_end + 1]])
            parts.append((parts[1][1] + 1, parts[1][1] + low_end))
            note = "; second low phase (GTR 15 Table A1/2b) = Table A1/1 repeated"

    expected = WLTC_PHASE_CHECKSUMS_KMH[key]
    if len(parts) != len(expected):
        raise CycleError(
            f"{what}: {len(parts)} phases in the package, GTR 15 Annex 1 has {len(expected)}"
        )
    phases = []
    t_start = 0.0
    for name, (first, last), checksum in zip(names, parts, expected):
        _check_sum(f"{what}, phase {name}", v_kmh[first : last + 1], checksum,
                   "UN GTR 15 Annex 1 Table A1/13")
        phases.append((name, t_start, float(last)))
        t_start = float(last)
    _check_sum(what, v_kmh, WLTC_TOTAL_CHECKSUMS_KMH[key], "UN GTR 15 Annex 1 Table A1/13")

    t_s = np.arange(v_kmh.size, dtype=np.float64)
    return DrivingCycle(
        name=f"wltc_{key}",
        t_s=t_s,
        v_mps=v_kmh / KMH_PER_MPS,
        gear=None,
        clutch_disengaged=None,
        phases=tuple(phases),
        source=(
            f"UN GTR 15 Annex 1, WLTC class {key}: wltp {_wltp_version()} (JRC), "
            f"{what}(); 1 Hz, t = sample index [s]; checksum "
            f"{WLTC_TOTAL_CHECKSUMS_KMH[key]:.1f} km/h verified against the package and "
            f"GTR 15 Table A1/13 (per phase and total){note}"
        ),
    )


def nedc() -> DrivingCycle:
    """New European Driving Cycle: 4 × ECE-15 (urban) + EUDC (extra-urban), UN R83 Annex 4a.

    The package's 1180-value table holds the speed at the end of each second of the
    cycle, i.e. at t = 1, 2, …, 1180 s (the ECE-15 acceleration 0→15 km/h ends at 15 s,
    the first deceleration at 28 s, as in R83 Annex 4a Appendix 1 Table 1); the standstill
    at t = 0 is prepended, giving 1181 samples and 1180 s. The prescribed gears and the
    clutch array of the package describe the same seconds ([t, t+1) for sample t) and are
    held over each second; the last sample repeats the last value.

    The package ships no checksum for the NEDC, so the table is checked against the
    regulation instead: 1180 values, v_max 120 km/h, distance 11.007 km within 10 m (see
    :data:`NEDC_DISTANCE_TOL_KM`), gears 0..6 with 6 reached.

    Notes
    -----
    The package's ``clutch`` array marks the clutch as depressed only before the first
    two drive-aways of the first ECE-15 (seconds 6–13 and 44–49); R83 Annex 4a also
    prescribes the clutch disengaged before the other drive-aways and in the last
    3 s of the ECE-15 decelerations to standstill. It is passed on as shipped; a driver
    model should operate the clutch itself for drive-away and gear changes.

    Returns
    -------
    DrivingCycle
        Named ``"nedc"``, speed [m/s] at t = 0, 1, …, 1180 s, gears 0 (neutral) … 6,
        clutch state, phases ``ece`` (0–780 s) and ``eudc`` (780–1180 s).

    Raises
    ------
    CycleError
        If the package table does not match the regulation.

    Examples
    --------
    >>> c = nedc()
    >>> c.duration_s, round(c.distance_m / 1000, 2), c.gear_at(1100.0)
    (1180.0, 11.01, 6)
    """
    module_name, func_name = "wltp.cycles.nedc", "cycle_data"
    what = f"{module_name}.{func_name}"
    data = _load_table(module_name, func_name)
    v_table = np.asarray(data["cycle"], dtype=np.float64)
    gears = np.asarray(data["gears"])
    clutch = np.asarray(data["clutch"])

    if v_table.size != NEDC_N_SAMPLES:
        raise CycleError(
            f"{what}: {v_table.size} speed values, UN R83 Annex 4a has {NEDC_N_SAMPLES} "
            "(4 x 195 s ECE-15 + 400 s EUDC)"
        )
    if gears.size != NEDC_N_SAMPLES or clutch.size != NEDC_N_SAMPLES:
        raise CycleError(
            f"{what}: {gears.size} gears and {clutch.size} clutch values, expected "
            f"{NEDC_N_SAMPLES} each"
        )
    v_kmh = np.concatenate([[0.0], v_table])
    t_s = np.arange(v_kmh.size, dtype=np.float64)
    v_max = float(v_kmh.max())
    if abs(v_max - NEDC_V_MAX_KMH) > 1e-9:
        raise CycleError(f"{what}: v_max is {v_max:g} km/h, UN R83 Annex 4a has 120 km/h")
    distance_km = float(np.trapezoid(v_kmh / KMH_PER_MPS, t_s)) / 1000.0
    if abs(distance_km - NEDC_DISTANCE_KM) > NEDC_DISTANCE_TOL_KM:
        raise CycleError(
            f"{what}: distance is {distance_km:.4f} km, UN R83 Annex 4a has "
            f"{NEDC_DISTANCE_KM:.3f} km (tolerance {NEDC_DISTANCE_TOL_KM:.3f} km)"
        )
    if gears.min() < 0 or gears.max() != NEDC_TOP_GEAR:
        raise CycleError(
            f"{what}: prescribed gears span {gears.min()}..{gears.max()}, "
            f"expected 0..{NEDC_TOP_GEAR}"
        )

    t_ece = 4 * NEDC_ECE_DURATION_S
    t_end = t_ece + NEDC_EUDC_DURATION_S
    return DrivingCycle(
        name="nedc",
        t_s=t_s,
        v_mps=v_kmh / KMH_PER_MPS,
        gear=np.concatenate([gears, gears[-1:]]).astype(np.int8),
        clutch_disengaged=np.concatenate([clutch, clutch[-1:]]).astype(bool),
        phases=(("ece", 0.0, t_ece), ("eudc", t_ece, t_end)),
        source=(
            f"UN R83 Annex 4a, NEDC (4 x ECE-15 + EUDC) with gears for a 6-speed manual: "
            f"wltp {_wltp_version()} (JRC), {what}(); speeds at t = 1..1180 s plus "
            f"standstill at t = 0; verified against the regulation: {NEDC_N_SAMPLES} "
            f"values, v_max {NEDC_V_MAX_KMH:g} km/h, distance {distance_km:.4f} km "
            f"(regulation {NEDC_DISTANCE_KM:.3f} km)"
        ),
    )
