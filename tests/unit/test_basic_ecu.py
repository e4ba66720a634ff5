"""Unit tests of the ``basic`` ECU (engine_sim/ecu/basic.py).

Calibration: configs/ecu/basic.yaml (+ its include basic_pedal_map.yaml):
idle 700 1/min, kp 0.10 N m/rpm, ki 0.30 N m/(rpm s), integrator <= 40 N m, band 300 1/min;
fuel cut-off above 1300 1/min after 0.5 s, re-entry below 1050 1/min, pedal threshold 0.01;
limiter 6500 1/min with 0.5 N m/rpm. Task period 10 ms.
"""

from __future__ import annotations

import copy
from pathlib import Path

import pytest
from pydantic import ValidationError

from engine_sim.config import load_config_tree
from engine_sim.ecu.basic import BasicEcu, BasicEcuParams
from engine_sim.signals import ActuatorBus, DriverBus, SensorBus

ROOT = Path(__file__).resolve().parents[2]
ECU_YAML = ROOT / "configs" / "ecu" / "basic.yaml"
DT = 0.01


@pytest.fixture(scope="module")
def tree() -> dict:
    tree, _source = load_config_tree(ECU_YAML)
    return tree


@pytest.fixture()
def ecu(tree) -> BasicEcu:
    return BasicEcu(BasicEcuParams.model_validate(copy.deepcopy(tree)))


class Bench:
    """The ECU on stand-in buses: set speed and pedal, run ticks, read the actuators."""

    def __init__(self, ecu: BasicEcu):
        self.ecu = ecu
        self.sensor, self.driver, self.act = SensorBus(), DriverBus(), ActuatorBus()

    def tick(self, n_rpm: float, pedal: float, ticks: int = 1) -> list[tuple[float, float]]:
        self.sensor.n_engine_rpm = n_rpm
        self.driver.pedal_accel = pedal
        out = []
        for _ in range(ticks):
            self.ecu.step(DT, self.sensor, self.driver, self.act)
            out.append((self.act.torque_request_Nm, self.act.fuel_cut))
        return out


def test_calibration_loads_through_the_include(tree):
    assert tree["pedal_map"]["y"][0] == 700  # from basic_pedal_map.yaml
    assert BasicEcuParams.model_validate(copy.deepcopy(tree)).idle.speed_rpm == 700


# --------------------------------------------------------------------------- pedal map


def test_pedal_map_between_breakpoints_is_bilinear(ecu):
    # pedal 0.23 in [0.2, 0.3]: wx = 0.3; 1600 1/min in [1500, 2000]: wy = 0.2
    # row 0.2: 0.8 * 44.7 + 0.2 * 43.0 = 44.36 ; row 0.3: 0.8 * 79.1 + 0.2 * 77.6 = 78.80
    # 0.7 * 44.36 + 0.3 * 78.80 = 31.052 + 23.64 = 54.692 N m
    assert ecu.desired_torque_Nm(0.23, 1600.0) == pytest.approx(54.692, rel=1e-12)


def test_pedal_map_at_breakpoints(ecu):
    assert ecu.desired_torque_Nm(1.0, 2000.0) == 320.0
    assert ecu.desired_torque_Nm(0.0, 700.0) == -21.5


def test_step_passes_the_pedal_demand_through(ecu):
    # at 1600 1/min: idle term 0.1 * (700 - 1600) = -90 < 54.692; limiter 0.5 * 4900 = 2450
    b = Bench(ecu)
    (req, cut), = b.tick(1600.0, 0.23)
    assert req == pytest.approx(54.692, rel=1e-12)
    assert cut == 0.0
    assert b.act.lambda_target == 1.0


# --------------------------------------------------------------------------- idle governor


def test_idle_governor_raises_the_request_below_idle(ecu):
    # 600 1/min, pedal 0: pedal demand -21.5 (700 column, clamped);
    # e = 100: integrator 0.3 * 100 * 0.01 = 0.3 per tick; P part 0.1 * 100 = 10
    b = Bench(ecu)
    (r1, c1), (r2, _c2) = b.tick(600.0, 0.0, ticks=2)
    assert ecu.torque_pedal_Nm == pytest.approx(-21.5)
    assert r1 == pytest.approx(10.3, rel=1e-12)  # 10 + 0.3
    assert r2 == pytest.approx(10.6, rel=1e-12)  # 10 + 0.6
    assert c1 == 0.0


def test_idle_integrator_is_limited(ecu):
    # 40 N m / 0.3 N m per tick = 134 ticks to the limit: request 10 + 40 = 50 N m
    b = Bench(ecu)
    out = b.tick(600.0, 0.0, ticks=200)
    assert out[-1][0] == pytest.approx(50.0, rel=1e-12)
    assert ecu.idle_integrator_Nm == 40.0


def test_idle_governor_gives_way_to_the_pedal(ecu):
    # 600 1/min, pedal 0.5: pedal demand 64.2 (700 column) > 10 (P part; integrator frozen)
    b = Bench(ecu)
    (req, _cut), = b.tick(600.0, 0.5)
    assert req == pytest.approx(64.2, rel=1e-12)
    assert ecu.idle_integrator_Nm == 0.0


# --------------------------------------------------------------------------- overrun fuel cut-off


def test_fuel_cut_engages_only_after_the_delay(ecu):
    # 2000 1/min, pedal 0: request -26.2 N m < 0 above 1300 1/min; delay 0.5 s = 50 ticks
    b = Bench(ecu)
    cuts = [c for _r, c in b.tick(2000.0, 0.0, ticks=60)]
    first = cuts.index(1.0) + 1  # ticks until the cut-off
    assert 50 <= first <= 51
    assert all(c == 0.0 for c in cuts[: first - 1])
    assert all(c == 1.0 for c in cuts[first - 1:])


def test_no_fuel_cut_below_the_cut_off_speed(ecu):
    # 1200 1/min < 1300, pedal 0: demand -23.12 N m, but no cut-off however long
    b = Bench(ecu)
    assert all(c == 0.0 for _r, c in b.tick(1200.0, 0.0, ticks=200))


def test_fuel_cut_timer_restarts_when_the_pedal_is_touched(ecu):
    b = Bench(ecu)
    b.tick(2000.0, 0.0, ticks=40)   # 0.4 s
    b.tick(2000.0, 0.02, ticks=1)   # pedal above the 0.01 threshold: timer back to 0
    cuts = [c for _r, c in b.tick(2000.0, 0.0, ticks=45)]
    assert max(cuts) == 0.0  # 0.45 s < 0.5 s since the restart


def test_fuel_cut_holds_between_re_entry_and_cut_off_speed_and_ends_below(ecu):
    b = Bench(ecu)
    b.tick(2000.0, 0.0, ticks=60)
    assert b.act.fuel_cut == 1.0
    # 1100 1/min: between re-entry (1050) and cut-off (1300): hysteresis keeps it
    assert all(c == 1.0 for _r, c in b.tick(1100.0, 0.0, ticks=20))
    # 1000 1/min < 1050: fuelling resumes at once
    (_req, cut), = b.tick(1000.0, 0.0)
    assert cut == 0.0
    assert ecu.fuel_cut is False


def test_pedal_ends_the_fuel_cut(ecu):
    b = Bench(ecu)
    b.tick(2000.0, 0.0, ticks=60)
    (_req, cut), = b.tick(2000.0, 0.2)
    assert cut == 0.0


# --------------------------------------------------------------------------- speed limiter


@pytest.mark.parametrize(
    "n_rpm, expected",
    [
        (6000.0, 250.0),  # ceiling 0.5 * (6500 - 6000) = 250 < pedal demand 270.6
        (6400.0, 50.0),   # 0.5 * 100 = 50 < pedal demand 238.12
        (6500.0, 0.0),    # at the limit: 0
    ],
)
def test_limiter_caps_the_request_near_max_speed(ecu, n_rpm, expected):
    b = Bench(ecu)
    (req, cut), = b.tick(n_rpm, 1.0)
    assert req == pytest.approx(expected, abs=1e-12)
    assert cut == 0.0


def test_limiter_is_inactive_well_below_max_speed(ecu):
    # 5000 1/min, full pedal: ceiling 750 > map value 316.1
    b = Bench(ecu)
    (req, _cut), = b.tick(5000.0, 1.0)
    assert req == pytest.approx(316.1, rel=1e-12)


def test_hard_limiter_cuts_injection_above_max_speed(ecu):
    # 6650 > 6500 + 100 1/min: injection off even with the pedal floored
    b = Bench(ecu)
    (_req, cut), = b.tick(6650.0, 1.0)
    assert cut == 1.0


# --------------------------------------------------------------------------- calibration checks


def test_pedal_axis_not_starting_at_zero_is_rejected_naming_it(tree):
    bad = copy.deepcopy(tree)
    bad["pedal_map"]["x"][0] = 0.02
    with pytest.raises(ValidationError) as exc:
        BasicEcuParams.model_validate(bad)
    assert "pedal_map.x: pedal axis must span 0..1 (got 0.02..1)" in str(exc.value)


def test_pedal_axis_not_reaching_one_is_rejected_naming_it(tree):
    bad = copy.deepcopy(tree)
    bad["pedal_map"]["x"][-1] = 0.95
    with pytest.raises(ValidationError) as exc:
        BasicEcuParams.model_validate(bad)
    assert "pedal_map.x: pedal axis must span 0..1 (got 0..0.95)" in str(exc.value)


def test_re_entry_above_cut_off_is_rejected_naming_both(tree):
    bad = copy.deepcopy(tree)
    bad["fuel_cut"]["re_entry_below_rpm"] = 1400
    with pytest.raises(ValidationError) as exc:
        BasicEcuParams.model_validate(bad)
    assert "re_entry_below_rpm (1400) must be below cut_off_above_rpm (1300)" in str(exc.value)


def test_unknown_calibration_key_is_rejected(tree):
    bad = copy.deepcopy(tree)
    bad["idle"]["speed_rmp"] = 700
    with pytest.raises(ValidationError, match="speed_rmp"):
        BasicEcuParams.model_validate(bad)
