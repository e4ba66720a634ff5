"""The crank-angle engine in the coupled model: basic ECU with its air path, driver, vehicle."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from engine_sim.config.schema import load_run
from engine_sim.cosim.run import execute_run

REPO = Path(__file__).resolve().parents[2]


def _run(tmp_path, base: str, duration: float | None, extra: str = ""):
    tmp_path.mkdir(parents=True, exist_ok=True)
    run = tmp_path / "run.yaml"
    text = f"base: {REPO / base}\n"
    if duration is not None:
        text += f"run:\n  name: short\n  duration_s: {duration}\n"
    text += extra
    run.write_text(text)
    return execute_run(load_run(run), tmp_path / "r.h5")


@pytest.fixture(scope="module")
def nedc_start(tmp_path_factory):
    ro = _run(tmp_path_factory.mktemp("crank"), "configs/runs/nedc_warm_crank.yaml", 150.0,
              "output:\n  crank_windows: [[70.0, 70.2]]\n")
    ch = {k: v[0] for k, v in ro.result.recorder.channels().items()}
    return ro, ch


def test_first_urban_cycles_within_tolerance(nedc_start):
    ro, _ch = nedc_start
    assert ro.ok, ro.result.reason
    assert ro.summary["trace_share_within"][0] >= 0.99


def test_idle_is_stable(nedc_start):
    """Standstill 1-10 s in neutral: 700 1/min held within a few revolutions per minute."""
    _ro, ch = nedc_start
    t, n = ch["time_s"], ch["n_engine_rpm"]
    idle = (t > 1.0) & (t < 10.0)
    assert abs(n[idle].mean() - 700.0) < 30.0
    assert n[idle].std() < 25.0


def test_lambda_and_torque_follow_their_targets_in_a_steady_phase(nedc_start):
    """Cruise at 32 km/h (65-84 s): lambda within 0.02 of 1, torque within 5 % + 1 N m of the request."""
    _ro, ch = nedc_start
    t = ch["time_s"]
    w = (t > 66.0) & (t < 84.0)
    assert abs(ch["lambda_sensed"][w].mean() - 1.0) < 0.02
    req, got = ch["torque_request_Nm"][w].mean(), ch["torque_engine_Nm"][w].mean()
    assert abs(got - req) < 0.05 * abs(req) + 1.0


def test_working_cycles_are_in_the_results_file(nedc_start):
    """One row per cylinder and working cycle: 150 s with the engine turning ~700-2000 1/min
    gives thousands of rows; each closes its mass balance."""
    from engine_sim.results.h5 import read_results

    ro, _ch = nedc_start
    cyc = read_results(ro.path).cycles
    n = cyc["imep_Pa"].size
    assert n > 2000
    assert set(np.unique(cyc["cylinder"])) == {0.0, 1.0, 2.0, 3.0}
    fired = cyc["fuel_injected_kg"] > 0
    assert np.all(np.abs(cyc["mass_in_minus_out_kg"] - cyc["mass_change_kg"])[fired] < 1e-6 * cyc["trapped_air_kg"][fired])
    assert np.all(np.diff(cyc["time_s"]) >= 0)


def test_crank_angle_traces_of_a_requested_window(nedc_start):
    """70.0-70.2 s at ~1970 1/min: 6.6 crank revolutions, about 2360 steps of 1 deg, 4 cylinders;
    pressures stay positive (expansion after early intake closing reaches ~0.2 bar) and fire."""
    from engine_sim.results.h5 import read_results

    ro, _ch = nedc_start
    import h5py

    with h5py.File(ro.path) as f:
        crank = {k: f["crank"][k][()] for k in f["crank"]}
        assert f["crank/p_cylinder_Pa"].attrs["units"] == "Pa"
    t = crank["time_s"]
    assert 69.99 <= t[0] and t[-1] <= 70.22
    assert 2200 < t.size < 2500
    p = crank["p_cylinder_Pa"]
    assert p.shape == (t.size, 4) and np.all(p > 0.05e5) and p.max() > 10e5
    assert read_results(ro.path).cycles["imep_Pa"].size > 0


def test_sensors_of_the_air_path_are_recorded(nedc_start):
    _ro, ch = nedc_start
    for name in ("p_manifold_Pa", "p_boost_Pa", "T_exhaust_K", "turbo_speed_rpm", "intake_lift_mm", "spark_deg_btdc"):
        assert name in ch and np.all(np.isfinite(ch[name]))


@pytest.mark.slow
@pytest.mark.parametrize("case", ["configs/runs/nedc_warm_crank.yaml", "configs/runs/wltc3b_warm_crank.yaml"])
def test_whole_cycles_with_the_crank_angle_engine(case, tmp_path):
    ro = _run(tmp_path, case, None)
    assert ro.ok, ro.result.reason
    s = {k: v[0] for k, v in ro.summary.items()}
    assert s["trace_share_within"] >= 0.99
    assert abs(s["distance_km"] / s["cycle_distance_km"] - 1.0) < 0.01
    assert 5.0 < s["fuel_l_per_100km"] < 9.0
    if "nedc" in case:
        # the black-box baseline with tables from the bench sweep burns the same fuel (thesis fig 2.6)
        fb = _run(tmp_path / "fb", "configs/runs/nedc_warm_map_from_bench.yaml", None)
        assert fb.summary["fuel_mass_g"][0] == pytest.approx(s["fuel_mass_g"], rel=0.03)
