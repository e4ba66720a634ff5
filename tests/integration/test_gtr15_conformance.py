"""Conformance of the GTR 15 Annex 1/2 implementation with the reference Gearshift tool.

The 125 cases (116 vehicles) and the tool's results live outside the package, in
``../shared/reference/wltp_gearshift/`` next to the repository checkout (ABOUT.md there
describes the files). Each case is run through :mod:`engine_sim.cycles.gtr15_class` and
:mod:`engine_sim.cycles.gtr15_gears` and compared second by second (gear, 0 = neutral,
from ``expected/shift_condensed.txt``) and per case (f_dsc, v_max, d_cycle, n_max,
n_min from ``expected/case_result.txt``).
"""

from __future__ import annotations

from functools import lru_cache
from pathlib import Path

import numpy as np
import pytest

from engine_sim.cycles.gtr15_class import (
    F_DSC_MIN, cap_speed_trace, cycle_distance_m, downscale_trace, downscaling_factor)
from engine_sim.cycles.gtr15_gears import Gtr15Inputs, gtr15_gears

REF = Path(__file__).resolve().parents[2] / ".." / "shared" / "reference" / "wltp_gearshift"

#: The issue's target share of identical case-seconds.
MIN_IDENTICAL_SHARE = 0.995
#: Case inputs whose f_dsc does not follow §8.3's rounding: vehicle 79 has
#: a1 r_max + b1 = 0.22495, which rounds to 0.225; the input holds 0.224 (the applied
#: value is the input's, as in the tool).
F_DSC_INPUT_EXCEPTIONS = {79: 0.225}

pytestmark = pytest.mark.skipif(
    not (REF / "expected" / "shift_condensed.txt").is_file(),
    reason=f"reference cases of the Gearshift Calculation Tool not found at {REF.resolve()}",
)


def _table(name: str) -> list[dict[str, str]]:
    lines = (REF / name).read_text().splitlines()
    head = [h.strip() for h in lines[0].split(",")]
    return [dict(zip(head, (c.strip() for c in ln.split(",")))) for ln in lines[1:] if ln.strip()]


@lru_cache(maxsize=1)
def reference() -> dict:
    """All reference tables, parsed once."""
    cases = {int(r["case"]): r for r in _table("inputs/case.txt")}
    vehicles = {int(r["veh"]): r for r in _table("inputs/vehicle.txt")}
    engine: dict[int, list[tuple[float, float, float]]] = {}
    for r in _table("inputs/engine.txt"):
        engine.setdefault(int(r["veh"]), []).append((float(r["n"]), float(r["p"]), float(r["ASM"])))
    gearbox: dict[int, dict[int, float]] = {}
    for r in _table("inputs/gearbox.txt"):
        gearbox.setdefault(int(r["veh"]), {})[int(r["g"])] = float(r["ndv"])
    traces: dict[str, list[float]] = {}
    for r in _table("inputs/trace.txt"):
        traces.setdefault(r["class"].replace("class", "").strip(), []).append(float(r["v"]))
    shifts: dict[int, list[tuple[int, int]]] = {}
    for r in _table("expected/shift_condensed.txt"):
        state = r["gear_or_clutch"].removeprefix("MANUAL-")
        shifts.setdefault(int(r["case"]), []).append((int(r["t"]), 0 if state == "NEUTRAL" else int(state)))
    results = {int(r["case"]): r for r in _table("expected/case_result.txt")}
    return dict(cases=cases, vehicles=vehicles, engine=engine, gearbox=gearbox,
                traces={k: np.array(v) for k, v in traces.items()}, shifts=shifts, results=results)


def expected_gears(case: int, n: int) -> np.ndarray:
    rows = reference()["shifts"][case]
    out = np.zeros(n, int)
    for (t0, g), nxt in zip(rows, rows[1:] + [(n, None)]):
        out[t0:nxt[0]] = g
    return out


def run_case(case: int):
    """Trace and gear schedule of one reference case by vcal's implementation."""
    ref = reference()
    c = ref["cases"][case]
    veh = ref["vehicles"][int(c["veh"])]
    cls = c["class"].replace("class", "").strip()
    v = ref["traces"][cls].copy()
    f0, f1, f2 = float(veh["f0"]), float(veh["f1"]), float(veh["f2"])
    tm, p_rated = float(veh["m_test"]), float(veh["p_rated"])
    # the tool reports r_max as the maximum over the downscaling period; the f_dsc of the
    # case inputs follow from §8.3's fixed second
    r_max, _ = downscaling_factor(cls, p_rated, f0, f1, f2, tm, v)
    _, f_calc = downscaling_factor(cls, p_rated, f0, f1, f2, tm)
    f_dsc = f_calc if int(c["calc_dsc"]) else float(c["f_dsc"])
    if int(c["do_dsc"]) and f_dsc > F_DSC_MIN:
        v = downscale_trace(v, cls, f_dsc)
    if int(c["do_cap"]) and float(c["v_cap"]) > 0:
        v = cap_speed_trace(v, cls, float(c["v_cap"]))
    curve = np.array(ref["engine"][int(c["veh"])])
    ndv = ref["gearbox"][int(c["veh"])]
    inp = Gtr15Inputs(
        p_rated_kW=p_rated, n_rated_rpm=float(veh["n_rated"]), n_idle_rpm=float(veh["n_idle"]),
        ndv=tuple(ndv[g] for g in sorted(ndv)), f0_N=f0, f1_N_per_kmh=f1, f2_N_per_kmh2=f2,
        test_mass_kg=tm, full_load_n_rpm=tuple(curve[:, 0]), full_load_p_kW=tuple(curve[:, 1]),
        asm_percent=tuple(100.0 * curve[:, 2]), safety_margin=float(veh["SM"]),
        n_min_drive_1_rpm=float(c["n_min1"]), n_min_drive_12_rpm=float(c["n_min12"]),
        n_min_drive_2d_rpm=float(c["n_min2d"]), n_min_drive_2_rpm=float(c["n_min2"]),
        n_min_drive_set_rpm=float(c["n_min3"]), n_min_drive_up_rpm=float(c["n_min3a"]),
        n_min_drive_down_rpm=float(c["n_min3d"]), n_min_drive_up_start_rpm=float(c["n_min3as"]),
        n_min_drive_down_start_rpm=float(c["n_min3ds"]),
        t_start_phase_s=float(c["t_start"]) if float(c["t_start"]) > 0 else -1.0,
        suppress_gear0_downshifts=bool(int(c["supp0"])),
    )
    return v, r_max, f_calc, gtr15_gears(v, inp)


@lru_cache(maxsize=1)
def all_results() -> dict:
    out = {}
    for case in sorted(reference()["cases"]):
        v, r_max, f_dsc, s = run_case(case)
        out[case] = (v, r_max, f_dsc, s, expected_gears(case, v.size))
    return out


def _applied(f_dsc: float) -> float:
    return f_dsc if f_dsc > F_DSC_MIN else 0.0


def test_gears_identical_per_second():
    res = all_results()
    total = same = 0
    differing = []
    for case, (v, _r, _f, s, exp) in res.items():
        ok = s.gear == exp
        total += ok.size
        same += int(ok.sum())
        if not ok.all():
            differing.append((case, int(np.argmin(ok)), int((~ok).sum())))
    share = same / total
    assert share >= MIN_IDENTICAL_SHARE, (
        f"{share:.4%} of {total} case-seconds identical; differing (case, first second, n): {differing}")


def test_case_results():
    res = all_results()
    bad = []
    for case, (v, r_max, f_calc, s, _e) in res.items():
        exp = reference()["results"][case]
        checks = {
            "r_max": (round(r_max, 3), float(exp["r_max"]), 0.0011),
            # case_result reports f_dsc as 0 and v_sum of the original trace; the applied
            # f_dsc is the case input, which the tool derived from r_max
            "f_dsc": (f_calc, F_DSC_INPUT_EXCEPTIONS.get(
                case, _applied(float(reference()["cases"][case]["f_dsc"]))), 1e-9),
            "v_max": (float(v.max()), float(exp["v_max"]), 0.051),
            "d_cycle": (cycle_distance_m(v), float(exp["d_cycle"]), 0.051),
            "n_max1": (s.n_max1_rpm, float(exp["n_max1"]), 0.0051),
            "n_max2": (s.n_max2_rpm, float(exp["n_max2"]), 0.0051),
            "n_max3": (s.n_max3_rpm, float(exp["n_max3"]), 0.0051),
            "n_max": (s.n_max_rpm, float(exp["n_max"]), 0.0051),
            "v_max_vehicle": (s.v_max_vehicle_kmh, float(exp["v_max_v"]), 0.051),
            "ng_vmax": (s.ng_vmax, int(exp["g_v_max"]), 0),
            "n_min1": (s.n_min_drive_rpm["1"], float(exp["n_min1"]), 0.0051),
            "n_min12": (s.n_min_drive_rpm["1_to_2"], float(exp["n_min12"]), 0.0051),
            "n_min2d": (s.n_min_drive_rpm["2_decel_to_stop"], float(exp["n_min2d"]), 0.0051),
            "n_min2": (s.n_min_drive_rpm["2"], float(exp["n_min2"]), 0.0051),
            "n_min3": (s.n_min_drive_rpm["set"], float(exp["n_min3"]), 0.0051),
        }
        for key, (got, want, tol) in checks.items():
            if abs(got - want) > tol:
                bad.append(f"case {case} {key}: {got} vs {want}")
    assert not bad, "; ".join(bad[:30]) + f" ({len(bad)} in all)"
