"""Validation metrics against hand-computed small examples (thesis eqs 4.1–4.4, cumulative, trace)."""

from __future__ import annotations

import numpy as np
import pytest

from engine_sim.validation.core import compute_validation
from engine_sim.validation.cumulative import (cumulative, end_value_error_pct, relative_difference_to_reference_pct,
                                              running_relative_deviation_pct)
from engine_sim.validation.deviation import (absolute_deviation, correlation, estimate_lag_s, relative_deviation_pct,
                                             rmse, signal_stats)
from engine_sim.validation.normalise import normalisation_reference, normalised_profiles
from engine_sim.validation.thresholds import Thresholds
from engine_sim.validation.trace import trace_tolerance
from engine_sim.validation.windows import fixed_windows, window_stats


def test_normalised_positive_profile_eqs_4_1_4_2():
    meas = np.array([0.0, 50.0, 200.0, 100.0])
    sim = np.array([10.0, 60.0, 220.0, 90.0])
    m, s, ref = normalised_profiles(meas, sim)
    assert ref == 200.0
    assert m.tolist() == [0.0, 25.0, 100.0, 50.0]
    assert s.tolist() == pytest.approx([5.0, 30.0, 110.0, 45.0], rel=1e-15)


def test_normalised_negative_profile_eqs_4_3_4_4():
    meas = np.array([-10.0, -40.0, -20.0])  # e.g. friction torque, continuously negative
    sim = np.array([-12.0, -36.0, -20.0])
    m, s, ref = normalised_profiles(meas, sim)
    assert ref == 40.0  # -min(meas)
    assert m.tolist() == [-25.0, -100.0, -50.0]
    assert s.tolist() == [-30.0, -90.0, -50.0]


def test_normalised_mixed_sign_refers_to_the_largest_peak():
    assert normalisation_reference(np.array([-30.0, 10.0, 20.0])) == 30.0
    assert normalisation_reference(np.array([-5.0, 10.0])) == 10.0
    m, s, ref = normalised_profiles(np.zeros(3), np.ones(3))
    assert ref == 0.0 and np.isnan(m).all() and np.isnan(s).all()


def test_pointwise_deviations_rmse_correlation():
    meas = np.array([1.0, 2.0, 3.0, 4.0])
    sim = np.array([1.5, 2.0, 2.0, 4.5])
    assert absolute_deviation(sim, meas).tolist() == [0.5, 0.0, -1.0, 0.5]
    # reference max(meas) = 4 -> deviations in % of 4
    assert relative_deviation_pct(sim, meas).tolist() == [12.5, 0.0, -25.0, 12.5]
    assert rmse(sim, meas) == pytest.approx(np.sqrt((0.25 + 0 + 1 + 0.25) / 4))
    # Pearson r by hand: sim − 2.5 = [-1, -0.5, -0.5, 2], meas − 2.5 = [-1.5, -0.5, 0.5, 1.5];
    # Σ products 4.5, Σ squares 5.5 and 5 -> r = 4.5 / √27.5
    assert correlation(sim, meas) == pytest.approx(4.5 / np.sqrt(27.5), rel=1e-12)
    assert np.isnan(correlation(np.ones(4), meas))


def test_lag_estimate_finds_a_sensor_delay():
    dt = 0.01
    t = np.arange(0, 20, dt)
    sim = np.sin(0.7 * t) + 0.3 * np.sin(2.3 * t)
    meas = np.interp(t - 0.25, t, sim)  # measured 0.25 s late
    assert estimate_lag_s(sim, meas, dt) == pytest.approx(0.25)
    assert estimate_lag_s(meas, sim, dt) == pytest.approx(-0.25)
    assert np.isnan(estimate_lag_s(np.ones(t.size), meas, dt))


def test_signal_stats_hand_example():
    s = signal_stats("x", "N*m", np.array([2.0, 4.0, 6.0, 9.0]), np.array([2.0, 4.0, 6.0, 8.0]), 1.0, max_lag_s=0)
    assert s.reference == 8.0
    assert s.mean_deviation == 0.25 and s.mae == 0.25 and s.max_abs_deviation == 1.0
    assert s.rmse == 0.5 and s.nrmse_pct == 6.25
    assert s.mean_meas == 5.0 and s.mean_sim == 5.25


def test_cumulative_and_running_deviation():
    # flow samples stand for the tick ending at them: c = [0, dt*r1, dt*(r1+r2), ...]
    c_meas = cumulative(np.array([9.0, 1.0, 2.0, 1.0]), 2.0)
    c_sim = cumulative(np.array([0.0, 1.0, 3.0, 1.0]), 2.0)
    assert c_meas.tolist() == [0.0, 2.0, 6.0, 8.0]
    assert c_sim.tolist() == [0.0, 2.0, 8.0, 10.0]
    assert running_relative_deviation_pct(c_sim, c_meas).tolist() == [0.0, 0.0, 25.0, 25.0]
    assert end_value_error_pct(c_sim, c_meas) == 25.0
    assert relative_difference_to_reference_pct(c_meas, c_sim).tolist() == [0.0, 0.0, -20.0, -20.0]


def test_trace_tolerance_hand_example():
    ref = np.full(10, 10.0)
    v = ref.copy()
    v[2:5] += 3.0 / 3.6  # 3 samples 3 km/h too fast
    v[7] -= 2.5 / 3.6  # 1 sample 2.5 km/h too slow
    v[9] += 1.9 / 3.6  # inside the band
    tt = trace_tolerance(v, ref, 0.5, 2.0)
    assert tt.share_outside == pytest.approx(0.4)
    assert tt.time_outside_s == pytest.approx(2.0)
    assert tt.longest_excursion_s == pytest.approx(1.5)
    assert tt.n_excursions == 2
    assert tt.max_error_kmh == pytest.approx(3.0)


def test_window_stats_hand_example():
    t = np.arange(6.0)
    meas = np.array([0.0, 1, 2, 3, 4, 5])
    sim = meas + np.array([1.0, 1, 0, 0, -2, 2])
    wins = fixed_windows(0.0, 5.0, 2.0)
    assert wins == [("w1", 0.0, 2.0), ("w2", 2.0, 4.0), ("w3", 4.0, 5.0)]
    rows = window_stats(t, sim, meas, wins)
    assert [r["samples"] for r in rows] == [2, 2, 2]
    assert [r["mean_deviation"] for r in rows] == [1.0, 0.0, 0.0]
    assert [r["rmse"] for r in rows] == [1.0, 0.0, 2.0]
    assert rows[2]["mean_meas"] == 4.5


def test_thresholds_pass_fail_and_defaults():
    th = Thresholds.model_validate({
        "signals": {"default": {"rmse_max": 1.0}, "y": {"rmse_max": 0.1, "correlation_min": 0.99}},
        "cumulative": {"default": {"end_error_pct_max": 2.5}},
    })
    t = np.arange(5.0)
    meas = {"y": np.array([1.0, 2, 3, 4, 5]), "m_dot_fuel_kg_s": np.array([1.0, 1, 1, 1, 1])}
    sim = {"y": meas["y"] + 0.5, "m_dot_fuel_kg_s": np.array([1.0, 1.02, 1.02, 1.02, 1.02])}
    res = compute_validation("coupled", t, sim, {"y": "m", "m_dot_fuel_kg_s": "kg/s"}, meas, th, dt_s=1.0)
    by = {(c.item, c.metric): c for c in res.checks}
    assert by[("y", "rmse")].passed is False and by[("y", "rmse")].limit == "<= 0.1"
    assert by[("y", "correlation")].passed is True
    assert by[("m_dot_fuel_kg_s", "rmse")].limit == "<= 1"  # the default
    fuel = by[("fuel", "end_error_pct")]
    assert fuel.value == pytest.approx(2.0) and fuel.passed is True
    assert not res.passed and res.n_failed == 1
    with pytest.raises(Exception, match="rmse_maxx"):
        Thresholds.model_validate({"signals": {"y": {"rmse_maxx": 1}}})
