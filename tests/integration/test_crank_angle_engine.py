"""The crank-angle engine on the virtual bench: conservation, step convergence, trends."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from engine_sim.engine.crank_angle import Actuators, CrankAngleEngine, load_engine_params, run_point
from engine_sim.engine.crank_angle import kernel as K
from vcal_cli.main import app

REPO = Path(__file__).resolve().parents[2]
ENGINE = REPO / "configs/engines/ref_2l0_tgdi.yaml"
PART = Actuators(throttle=1.0, lift_mm=3.0, wastegate=1.0, spark_deg_btdc=20.0)


@pytest.fixture(scope="module")
def params():
    return load_engine_params(ENGINE)


@pytest.fixture(scope="module")
def engine(params):
    return CrankAngleEngine(params)


def point(engine, act=PART, **kw):
    return run_point(engine, kw.pop("n_rpm", 2000.0), replace(act), **kw)


def test_mass_and_energy_close_per_working_cycle(engine):
    """Per cylinder and cycle: inflow - outflow + injected fuel = change of mass (1e-6 rel.),
    and dU = (H_in - H_out) - W - Q_wall with absolute enthalpies (energy of the fuel
    included), closing to 0.5 % of the fuel energy."""
    r = point(engine)
    assert r.converged
    assert r.mass_balance_rel < 1e-6
    assert r.energy_balance_rel < 5e-3


def test_indicated_torque_integral_equals_cycle_work(engine, params):
    """Mean indicated torque x 4 pi equals the sum of the cylinders' cycle work (∮ p dV)."""
    point(engine)
    steps = int(round(720 / params.numerics.step_deg))
    engine.take_records()
    # align to a record boundary of cylinder 1 so that each cylinder closes one cycle
    tq = engine.advance(steps, 2000 * np.pi / 30).copy()
    rec = engine.take_records()
    assert len(rec) == 4
    W = rec[:, 14].sum()
    assert tq.mean() * 4 * np.pi == pytest.approx(W, rel=5e-3)


def test_step_size_convergence(params):
    """IMEP changes by less than 0.5 % when the crank step is halved (1.0 -> 0.5 deg)."""
    fine = params.model_copy(update={"numerics": params.numerics.model_copy(update={"step_deg": 0.5 * params.numerics.step_deg})})
    a = point(CrankAngleEngine(params), spark=20.0)
    b = point(CrankAngleEngine(fine), spark=20.0)
    assert abs(a.imep_bar / b.imep_bar - 1.0) < 5e-3


def test_late_spark_lowers_imep_and_raises_exhaust_temperature(engine):
    early = point(engine, spark=20.0)
    late = point(engine, spark=0.0)
    assert late.imep_bar < early.imep_bar * 0.97
    assert late.T_exhaust_K > early.T_exhaust_K + 30.0


def test_more_valve_overlap_raises_residual_gas(engine):
    base = point(engine, act=replace(PART, lift_mm=6.0))
    overlap = point(engine, act=replace(PART, lift_mm=6.0, ivt_deg=30.0, evt_deg=30.0))
    assert overlap.residual_gas_fraction > base.residual_gas_fraction * 1.3


def test_throttled_load_control_pumps_more_than_lift_control(engine):
    """Same load (about 100 N m at 2000 1/min): throttle with full lift vs lift with open throttle."""
    from engine_sim.engine.crank_angle import solve_torque

    lift = solve_torque(engine, 2000.0, 100.0, replace(PART), control="lift", tol_Nm=2.0)
    throttle = solve_torque(engine, 2000.0, 100.0, replace(PART), control="throttle", tol_Nm=2.0)
    assert abs(lift.torque_Nm - throttle.torque_Nm) < 4.0
    assert throttle.pmep_bar < lift.pmep_bar - 0.1  # PMEP is negative work: more negative = more loss
    assert throttle.bsfc_g_per_kWh > lift.bsfc_g_per_kWh


def test_rich_mixture_raises_torque_slightly(engine):
    """2000 1/min, naturally aspirated full load, spark at MBT: lambda 0.9 gives ~1 % more
    torque than lambda 1 (peak torque rich of stoichiometric, Heywood 1988 §15.3; Bosch:
    maximum power at lambda 0.85-0.95) and lambda 0.8 less than 0.9. With a homogeneous
    charge the thermodynamics alone gain less than the CO and H2 cost; the gain comes from
    the lean parcels of a nonuniform mixture wasting less O2 and the extra fuel's
    evaporation cooling."""
    full = replace(PART, lift_mm=9.9)
    torque = {lam: point(engine, full, lambda_target=lam, knock_limited=False).torque_Nm for lam in (1.0, 0.9, 0.8)}
    gain = torque[0.9] / torque[1.0] - 1.0
    assert 0.003 < gain < 0.03
    assert torque[0.8] < torque[0.9]


def test_cold_oil_lowers_bmep(engine):
    warm = point(engine, T_oil_K=363.15, spark=20.0)
    cold = point(engine, T_oil_K=273.15, spark=20.0)
    assert cold.fmep_bar > warm.fmep_bar * 1.3
    assert cold.bmep_bar < warm.bmep_bar


def test_actuators_are_latched_per_cylinder_at_intake_opening(engine, params):
    """A LIFT change in mid-cycle reaches each cylinder only at its next intake valve opening."""
    point(engine)
    lift_before = engine.la[:, K.L_LIFT].copy()
    engine.set_actuators(replace(PART, lift_mm=5.0))
    steps = int(round(720 / params.numerics.step_deg))
    seen = []
    for _ in range(steps // 16):  # a quarter cycle (180 deg): one intake opening
        engine.advance(4, 2000 * np.pi / 30)
        seen.append(engine.la[:, K.L_LIFT].copy())
    seen = np.array(seen)
    changed = (seen[-1] != lift_before).sum()
    assert changed == 1  # exactly one cylinder has had its intake opening in a quarter cycle
    assert np.all((seen == lift_before) | (seen == 5.0))


def test_cli_engine_point_and_bad_file(tmp_path):
    res = CliRunner().invoke(app, ["engine", "point", str(ENGINE), "--speed", "2000", "--lift", "3",
                                   "-o", str(tmp_path / "p.json")])
    assert res.exit_code == 0, res.output
    assert "bsfc_g_per_kWh" in res.stdout and (tmp_path / "p.json").exists()
    bad = tmp_path / "bad.yaml"
    bad.write_text(ENGINE.read_text().replace("bore_m: 0.0820", "bore_m: -1"))
    ratings = ENGINE.with_name("ref_2l0_tgdi_ratings.yaml")
    (tmp_path / ratings.name).write_text(ratings.read_text())
    res = CliRunner().invoke(app, ["engine", "point", str(bad), "--speed", "2000"])
    assert res.exit_code == 2 and "bad.yaml:" in res.stderr and "geometry.bore_m" in res.stderr


def test_cli_engine_sweep_writes_maps_the_map_engine_accepts(tmp_path):
    """One speed, one part load: HDF5 grids with units, a PNG, and `map` engine tables that
    validate in the `map` engine's schema when combined with the other engine data."""
    import h5py
    import yaml

    from engine_sim.engine.map_engine import MapEngineParams

    out, mp, png = tmp_path / "s.h5", tmp_path / "map.yaml", tmp_path / "s.png"
    res = CliRunner().invoke(app, ["engine", "sweep", str(ENGINE), "-o", str(out), "--speeds", "1500,3000",
                                   "--loads", "0.5", "--export-map", str(mp), "--plot", str(png)])
    assert res.exit_code == 0, res.output
    assert "minimum BSFC" in res.stdout
    with h5py.File(out) as f:
        assert f["points/bsfc_g_per_kWh"].shape == (2, 2) and f["points/bsfc_g_per_kWh"].attrs["units"] == "g/kWh"
        fl = f["curves/full_load_torque_Nm"][()]
    assert np.all(np.abs(fl / 320.0 - 1.0) < 0.03)
    tables = yaml.safe_load(mp.read_text())
    base = yaml.safe_load((REPO / "configs/engines/ref_2l0_tgdi_map.yaml").read_text())
    base.update(tables)
    MapEngineParams.model_validate(base)
    assert png.stat().st_size > 10_000


def test_transient_tip_in_shows_turbo_lag(tmp_path):
    """2000 1/min, full lift; the wastegate closes at 0.5 s: the torque first jumps to about
    the naturally aspirated level, then follows the turbocharger over more than 0.3 s."""
    from engine_sim.results.h5 import read_results

    prof = tmp_path / "tipin.csv"
    prof.write_text("time_s,speed_rpm,lift_mm,wastegate,spark_deg_btdc\n0.0,2000,9.9,1.0,20\n0.5,2000,9.9,1.0,20\n"
                    "0.51,2000,9.9,0.25,15\n3.0,2000,9.9,0.25,15\n")
    out = tmp_path / "t.h5"
    res = CliRunner().invoke(app, ["engine", "transient", str(ENGINE), "--profile", str(prof), "-o", str(out)])
    assert res.exit_code == 0, res.output
    r = read_results(out)
    t, tq, pb = r.timeseries["time_s"], r.timeseries["torque_Nm"], r.timeseries["p_boost_Pa"]
    final = tq[t > 2.8].mean()
    assert pb[t > 2.8].mean() > pb[(t > 0.4) & (t < 0.5)].mean() + 0.05e5  # boost builds after the tip-in
    t90 = t[np.argmax((t > 0.5) & (tq > 0.9 * final))]
    assert t90 - 0.5 > 0.3
    assert r.cycles["imep_Pa"].size > 100
    bad = tmp_path / "bad.csv"
    bad.write_text("time_s,speed\n0,2000\n1,2000\n")
    res = CliRunner().invoke(app, ["engine", "transient", str(ENGINE), "--profile", str(bad), "-o", str(out)])
    assert res.exit_code == 2 and "bad.csv:1: missing column 'speed_rpm'" in res.stderr


def _variant(params, **sections):
    import yaml

    from engine_sim.engine.crank_angle import CrankAngleEngineParams

    d = yaml.safe_load(yaml.safe_dump(params.model_dump(mode="json")))
    d.update(sections)
    return CrankAngleEngineParams.model_validate(d)


def test_wiebe_combustion_phases_the_burn_as_prescribed(params):
    """Wiebe d = 50 deg, m = 2, a = 6.908, delay 5 deg, spark 20 deg BTDC:
    CA50 = -20 + 5 + 50 (ln 2 / 6.908)^(1/3) = 8.23 deg after TDC."""
    import math

    p = _variant(params, combustion={"model": "wiebe", "duration_deg": 50.0, "shape_m": 2.0,
                                     "efficiency_a": 6.908, "ignition_delay_deg": 5.0})
    r = run_point(CrankAngleEngine(p), 2000.0, replace(PART), spark=20.0)
    expect = -20.0 + 5.0 + 50.0 * (math.log(2.0) / 6.908) ** (1.0 / 3.0)
    assert r.ca50_deg == pytest.approx(expect, abs=1.0)
    assert r.mass_balance_rel < 1e-6 and r.energy_balance_rel < 5e-3


def test_hohenberg_heat_transfer_is_selectable(params, engine):
    base = point(engine, spark=20.0)
    p = _variant(params, heat_transfer={"model": "hohenberg", "multiplier": 1.0})
    hoh = point(CrankAngleEngine(p), spark=20.0)
    assert hoh.converged and 0.8 < hoh.imep_bar / base.imep_bar < 1.2
    assert hoh.imep_bar != base.imep_bar


def test_friction_map_with_oil_viscosity_correction(params):
    """A flat 1.0 bar FMEP map: 1.0 bar with warm oil, x (mu(273 K)/mu_ref)^0.5 cold."""
    from engine_sim.engine.crank_angle.friction import oil_viscosity_Pa_s

    oil = params.friction.oil.model_dump()
    fm = {"model": "map", "fmep_bar": {"x": [1000, 6000], "y": [0, 25], "values": [[1.0, 1.0], [1.0, 1.0]]},
          "oil": oil, "reference_oil_temperature_K": 363.15, "viscosity_exponent": 0.5}
    e = CrankAngleEngine(_variant(params, friction=fm))
    assert e.friction_mep_Pa(2000.0, 60e5, 363.15, 8e5) == pytest.approx(1.0e5)
    ratio = oil_viscosity_Pa_s(273.15, oil["vogel_A_Pa_s"], oil["vogel_B_K"], oil["vogel_C_K"]) / \
        oil_viscosity_Pa_s(363.15, oil["vogel_A_Pa_s"], oil["vogel_B_K"], oil["vogel_C_K"])
    assert e.friction_mep_Pa(2000.0, 60e5, 273.15, 8e5) == pytest.approx(1.0e5 * ratio ** 0.5)


def test_twin_scroll_pairs_cylinders_a_revolution_apart():
    offsets = (0.0, 180.0, 360.0, 540.0)  # firing order positions of an I4
    assert [K.scroll_of_cylinder(o, 2) for o in offsets] == [0, 1, 0, 1]
    assert [K.scroll_of_cylinder(o, 1) for o in offsets] == [0, 0, 0, 0]


@pytest.fixture(scope="module")
def twin_engine():
    return CrankAngleEngine(load_engine_params(REPO / "configs/engines/ref_2l0_tgdi_twin_scroll.yaml"))


def test_twin_scroll_closes_mass_and_energy(twin_engine):
    r = point(twin_engine)
    assert r.converged and twin_engine.vs.shape[0] == 4
    assert r.mass_balance_rel < 1e-6
    assert r.energy_balance_rel < 5e-3


def test_twin_scroll_separates_pulses_at_low_speed_full_load(engine, twin_engine):
    """At 1250 1/min and 320 N m the neighbour's blowdown no longer meets a cylinder's valve
    overlap: less residual gas, and the turbine has energy to spare (wastegate more open)."""
    from engine_sim.engine.crank_angle import solve_torque

    full = replace(PART, lift_mm=9.9, spark_deg_btdc=5.0)
    single = solve_torque(engine, 1250.0, 320.0, replace(full), tol_Nm=3.0)
    twin = solve_torque(twin_engine, 1250.0, 320.0, replace(full), tol_Nm=3.0)
    assert abs(single.torque_Nm - twin.torque_Nm) < 6.0
    assert twin.residual_gas_fraction < 0.8 * single.residual_gas_fraction
    assert twin.actuators["wastegate"] > single.actuators["wastegate"] + 0.05


def test_end_gas_knock_integral_follows_load_and_spark(engine):
    """The Douaud-Eyzat end-gas integral of the records: far below 1 at part load, near 1
    at the knock-limited full load of the engine file's CA50 curve (RON 95), higher with
    earlier spark."""
    from engine_sim.engine.crank_angle import solve_torque

    part = point(engine)
    assert part.knock_integral < 0.4
    full = solve_torque(engine, 2000.0, 320.0, replace(PART, lift_mm=9.9, spark_deg_btdc=10.0), tol_Nm=3.0)
    assert 0.5 < full.knock_integral < 3.0
    # naturally aspirated full load (no boost feedback): 10 deg more advance, much more
    wot = replace(PART, lift_mm=9.9)
    late = run_point(engine, 2000.0, replace(wot), spark=10.0)
    early = run_point(engine, 2000.0, replace(wot), spark=20.0)
    assert early.knock_integral > 1.3 * late.knock_integral
