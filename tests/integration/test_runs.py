"""Whole driving cycles with the map engine, basic ECU and cycle driver."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import yaml
from typer.testing import CliRunner

from engine_sim.config.schema import load_run
from engine_sim.cosim.run import execute_run
from engine_sim.results.h5 import SCHEMA_VERSION, read_results
from vcal_cli.main import app

REPO = Path(__file__).resolve().parents[2]
REFERENCE = REPO / "tests" / "data" / "reference_kpis_map.yaml"
CASES = {"nedc": "configs/runs/nedc_warm_map.yaml", "wltc_3b": "configs/runs/wltc3b_warm_map.yaml"}


@pytest.fixture(scope="module", params=sorted(CASES))
def cycle_run(request, tmp_path_factory):
    out = tmp_path_factory.mktemp("runs") / f"{request.param}.h5"
    ro = execute_run(load_run(REPO / CASES[request.param]), out)
    return request.param, ro


def test_run_completes_within_trace_tolerance(cycle_run):
    name, ro = cycle_run
    s = {k: v[0] for k, v in ro.summary.items()}
    assert ro.result.status == "completed", ro.result.reason
    assert s["trace_share_within"] >= 0.99, name
    assert abs(s["distance_km"] / s["cycle_distance_km"] - 1.0) < 0.01


def test_cycle_totals_match_regulation(cycle_run):
    name, ro = cycle_run
    s = {k: v[0] for k, v in ro.summary.items()}
    expected = {"nedc": (1180.0, 11.0), "wltc_3b": (1800.0, 23.27)}[name]
    assert s["duration_s"] == pytest.approx(expected[0], abs=0.01)
    assert s["cycle_distance_km"] == pytest.approx(expected[1], abs=0.05)


def test_traction_energy_equals_road_load_integral_over_target(cycle_run):
    """Simulated traction work at the tires vs ∫(m a + F_RL) v dt over the target trace."""
    _name, ro = cycle_run
    s = {k: v[0] for k, v in ro.summary.items()}
    assert s["traction_energy_pos_J"] == pytest.approx(s["target_traction_energy_pos_J"], rel=0.01)
    net = s["traction_energy_pos_J"] + s["traction_energy_neg_J"]
    assert net == pytest.approx(s["target_traction_energy_net_J"], rel=0.01)


def test_driveline_energy_audit_closes(cycle_run):
    _name, ro = cycle_run
    assert abs(ro.summary["energy_balance_residual"][0]) < 2e-3


def test_fuel_consumption_plausible(cycle_run):
    """2.0 l 170 kW turbo petrol, 1380 kg, warm: 5.5-8.5 l/100 km on NEDC and WLTC."""
    _name, ro = cycle_run
    fc = ro.summary["fuel_l_per_100km"][0]
    assert 5.5 < fc < 8.5
    co2 = ro.summary["co2_g_per_km"][0]
    assert co2 == pytest.approx(fc * 10 * 0.745 * 0.8475 * 44.0095 / 12.011, rel=1e-3)


def test_results_file_is_self_describing(cycle_run):
    name, ro = cycle_run
    r = read_results(ro.path)
    assert r.schema_version == SCHEMA_VERSION and r.status == "completed"
    assert r.models["engine"]["model"] == "map" and r.models["ecu"]["model"] == "basic"
    assert yaml.safe_load(r.config_yaml)["run"]["name"] == ro.result.model.run.config.run.name
    t = r.timeseries["time_s"]
    assert np.allclose(np.diff(t), 0.01)
    assert r.units["v_vehicle_mps"] == "m/s" and r.units["torque_engine_Nm"] == "N*m"
    assert "p_manifold_Pa" not in r.timeseries  # produced by no model of this run
    assert r.meta["cycle"] == name


def test_regression_against_reference(cycle_run, regen_reference):
    """KPIs against tests/data (regenerate only on purpose: pytest --regen-reference)."""
    name, ro = cycle_run
    keys = ("fuel_mass_g", "distance_km", "co2_g_per_km", "traction_energy_pos_J")
    now = {k: float(ro.summary[k][0]) for k in keys}
    ref = yaml.safe_load(REFERENCE.read_text()) if REFERENCE.exists() else {}
    if regen_reference:
        ref[name] = now
        REFERENCE.write_text(yaml.safe_dump(ref, sort_keys=True))
    assert name in ref, "no reference; run pytest --regen-reference once"
    for k in keys:
        assert now[k] == pytest.approx(ref[name][k], rel=2e-3), k


def test_cli_run_prints_kpis_and_writes_file(tmp_path):
    run = tmp_path / "short.yaml"
    run.write_text(f"base: {REPO / CASES['nedc']}\nrun:\n  name: short\n  duration_s: 120\n")
    out = tmp_path / "short.h5"
    res = CliRunner().invoke(app, ["run", str(run), "-o", str(out)])
    assert res.exit_code == 0, res.output
    assert "fuel_l_per_100km" in res.stdout and "completed" in res.stdout
    r = read_results(out)
    assert r.summary["duration_s"] == pytest.approx(120.0)
    assert not list(tmp_path.glob("*.tmp"))


def test_failed_run_keeps_results_marked_failed(tmp_path):
    """A driver who drops the clutch at drive-away stalls the engine: the run stops,
    writes what it computed with status 'failed' and the reason, and exits 1."""
    run = tmp_path / "stall.yaml"
    run.write_text(
        f"base: {REPO / CASES['nedc']}\nrun:\n  name: stall\noverrides:\n"
        "  driver.clutch_vs_engine_speed.values: [0, 0, 0, 0, 0, 0]\n"
        "  driver.clutch_lockup_rpm: 100\n"
    )
    out = tmp_path / "stall.h5"
    res = CliRunner().invoke(app, ["run", str(run), "-o", str(out), "-q"])
    assert res.exit_code == 1
    assert "engine stalled" in res.stderr
    r = read_results(out)
    assert r.status == "failed" and "engine stalled at t =" in r.meta["reason"]
    assert 5.0 < r.timeseries["time_s"][-1] < 1180.0
