"""UN GTR 15 Annex 2 gear selection: hand-checkable rules and the reference car's data."""

import math
from pathlib import Path

import numpy as np
import pytest

from engine_sim.config import ConfigError, load_config_tree
from engine_sim.cycles.gtr15_gears import Gtr15Inputs, classify_phases, gtr15_gears, ACCEL_FROM_STOP, STANDSTILL
from engine_sim.cycles.vehicle_data import load_gtr15_vehicle, wltc_gear_schedule

VEH = "configs/vehicles/premium_small_6mt_gtr15.yaml"

INP = Gtr15Inputs(p_rated_kW=100, n_rated_rpm=5000, n_idle_rpm=800, ndv=(120.0, 70.0, 45.0, 35.0, 28.0),
                  f0_N=150, f1_N_per_kmh=0.5, f2_N_per_kmh2=0.035, test_mass_kg=1400,
                  full_load_n_rpm=(800, 2000, 5000, 6000), full_load_p_kW=(15, 60, 100, 90))


def test_n_min_drive_and_n_max_hand_values():
    v = np.r_[np.zeros(5), np.arange(1.0, 51.0), np.full(10, 50.0), np.arange(49.0, -1, -1.0), np.zeros(5)]
    s = gtr15_gears(v, INP)
    # §2.(k): 800, 1.15 x 800 = 920, 800, 0.9 x 800 = 720, 800 + 0.125 (5000 - 800) = 1325
    assert s.n_min_drive_rpm == {"1": 800, "1_to_2": 920, "2_decel_to_stop": 800, "2": 720, "set": 1325}
    # §2.(g): 95 % of 100 kW between 5000 (100 kW) and 6000 (90 kW): 5000 + 5/10 x 1000
    assert s.n_max1_rpm == pytest.approx(5500.0)
    assert s.n_max2_rpm == pytest.approx(INP.ndv[s.ng_vmax - 1] * 50.0)
    # standstill neutral, first gear from the second before the start (§3.2), no upshift
    # in the deceleration, neutral at the end
    assert s.gear[0] == 0 and s.gear[4] == 1 and s.gear[-1] == 0
    dec = slice(66, 110)
    assert np.all(np.diff(s.gear[dec]) <= 0)


def test_possible_gear_by_engine_speed():
    # constant 50 km/h: gear 5 gives 1400 >= 1325 (n_min_drive_set), so 5 is the highest
    v = np.r_[np.zeros(3), np.arange(2.0, 52.0, 2.0), np.full(40, 50.0), np.arange(48.0, -2, -2.0), np.zeros(3)]
    s = gtr15_gears(v, INP)
    assert s.gear[60] == 5


def test_phases():
    v = np.array([0, 0, 0, 0, 2, 4, 6, 8, 8, 8, 8, 6, 4, 2, 0, 0], float)
    ph = classify_phases(v)
    assert ph.code[1] == STANDSTILL and ph.code[4] == ACCEL_FROM_STOP


def test_reference_car_data_derived_from_configs():
    data = load_gtr15_vehicle(VEH)
    veh, _ = load_config_tree("configs/vehicles/premium_small_6mt.yaml")
    eng, _ = load_config_tree("configs/engines/ref_2l0_tgdi_map.yaml")
    r = veh["wheel"]["rolling_radius_m"]
    ndv = [i * veh["final_drive"]["ratio"] * 60 / (2 * math.pi * r * 3.6) for i in veh["gearbox"]["ratios"]]
    assert data.n_per_v_rpm_per_kmh == pytest.approx(ndv, abs=5e-4)
    fl = eng["full_load_torque_Nm"]
    p = [t * n * math.pi / 30 / 1000 for n, t in zip(fl["x"], fl["values"])]
    assert data.full_load.speed_rpm == fl["x"]
    assert data.full_load.power_kW == pytest.approx(p, abs=0.006)
    assert data.idle_speed_rpm == eng["idle_speed_rpm"]
    assert data.test_mass_kg == veh["mass_kg"]
    assert data.road_load.f0_N == pytest.approx(veh["road_load"]["rolling_coefficient"] * veh["mass_kg"] * 9.80665, abs=0.01)


def test_reference_car_schedule():
    res = wltc_gear_schedule(load_gtr15_vehicle(VEH))
    assert res.wltc_class == "3b" and res.f_dsc == 0.0
    assert res.cycle.gear.max() == 6 and res.cycle.duration_s == 1800
    assert res.distance_m == pytest.approx(23266.3, abs=0.1)


def test_vehicle_data_errors(tmp_path):
    bad = tmp_path / "v.yaml"
    src = Path(VEH).read_text()
    text = src.replace("idle_speed_rpm: 700", "idle_speed_rmp: 700")
    bad.write_text(text)
    with pytest.raises(ConfigError, match="idle_speed_rmp"):
        load_gtr15_vehicle(bad)
    bad.write_text(src.replace("[108.915, 61.347", "[61.347, 108.915"))
    with pytest.raises(ConfigError, match="decreasing n/v"):
        load_gtr15_vehicle(bad)
