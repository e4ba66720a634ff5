"""SAE J2951 drive-quality indices against their definitions on constructed traces."""

from __future__ import annotations

import numpy as np
import pytest

from engine_sim.validation.j2951 import RoadLoad, j2951_indices, moving_average_5, smooth_speed


def test_moving_average_hand_example():
    assert moving_average_5(np.array([0.0, 0, 5, 0, 0])).tolist() == pytest.approx([5 / 3, 1.25, 1.0, 1.25, 5 / 3])
    v = np.array([0.0, 0.0, 0.1, 0.0, 0.0, 0.0, 0.0])
    # two passes spread a 0.1 m/s blip to at most 0.1/5*... < 0.03 -> all zero after the threshold
    assert smooth_speed(v).tolist() == [0.0] * 7


def _trace():
    """10 Hz target: 5 m/s, ramp at 1 m/s² to 15 m/s, 20 s steady, ramp down to 5 m/s (never near 0)."""
    t = np.arange(0, 60.0001, 0.1)
    v = np.interp(t, [0, 5, 15, 35, 45, 60], [5, 5, 15, 15, 5, 5])
    return t, v


def test_identical_traces_give_zero_indices():
    t, v = _trace()
    j = j2951_indices(t, v, v, RoadLoad(100.0, 2.0, 0.4, 1500.0))
    for name in ("ER_pct", "DR_pct", "EER_pct", "ASCR_pct", "IWR_pct", "RMSSE_kmh"):
        assert getattr(j, name) == pytest.approx(0.0, abs=1e-12)


def test_scaled_trace_known_answers():
    """Driven = s · target. With only an inertia term (A = B = C = 0):

    D ∝ s, a ∝ s, F_I·Δd ∝ s², so DR = (s − 1)·100, ASCR = (s − 1)·100, IWR = (s² − 1)·100,
    ER = (s² − 1)·100 (CE is the positive inertia work), EER = [1 − s/s²]·100 = (1 − 1/s)·100,
    RMSSE = (s − 1)·rms(v_T) (smoothing is linear, the threshold never acts at ≥ 5 m/s).
    """
    t, v = _trace()
    s = 1.04
    j = j2951_indices(t, s * v, v, RoadLoad(0.0, 0.0, 0.0, 1500.0))
    assert j.DR_pct == pytest.approx(4.0, rel=1e-9)
    assert j.ASCR_pct == pytest.approx(4.0, rel=1e-9)
    assert j.IWR_pct == pytest.approx((s * s - 1) * 100, rel=1e-9)
    assert j.ER_pct == pytest.approx((s * s - 1) * 100, rel=1e-9)
    assert j.EER_pct == pytest.approx((1 - 1 / s) * 100, rel=1e-9)
    vs = smooth_speed(v)
    assert j.RMSSE_kmh == pytest.approx((s - 1) * np.sqrt(np.mean(vs ** 2)) * 3.6, rel=1e-9)
    # target sums by hand: distance = Σ v·0.1, ASC = total speed change up and down (with
    # smoothing the ramps keep their area): 10 + 10 m/s
    assert j.distance_target_m == pytest.approx(np.sum(vs) * 0.1)
    assert j.ASC_target_m_s == pytest.approx(20.0, rel=1e-3)
    # IW of the target: 1.015·m·a·v over the up-ramp: 1.015·1500·∫ v dv = 1.015·1500·(15² − 5²)/2
    assert j.IW_target_J == pytest.approx(1.015 * 1500 * (15 ** 2 - 5 ** 2) / 2, rel=2e-3)


def test_constant_speed_road_load_only():
    """Steady speeds: CE = Σ F_RL·v·Δt; driving 10 % faster with F = C·v² gives ER = 1.1³ − 1."""
    t = np.arange(0, 100.0001, 0.1)
    vt = np.full(t.size, 20.0)
    j = j2951_indices(t, 1.1 * vt, vt, RoadLoad(0.0, 0.0, 0.5, 1500.0))
    assert j.CE_target_J == pytest.approx(0.5 * 20 ** 3 * 0.1 * t.size)
    assert j.ER_pct == pytest.approx((1.1 ** 3 - 1) * 100)
    assert j.DR_pct == pytest.approx(10.0)
    assert j.EER_pct == pytest.approx((1 - 1.1 / 1.1 ** 3) * 100)
    assert j.RMSSE_kmh == pytest.approx(2.0 * 3.6)
    assert np.isnan(j.IWR_pct) and np.isnan(j.ASCR_pct)  # no acceleration in the target: undefined ratios


def test_resampling_from_100hz():
    t10, v10 = _trace()
    t100 = np.arange(0, 60.0001, 0.01)
    v100 = np.interp(t100, t10, v10)
    a = j2951_indices(t10, 1.02 * v10, v10, RoadLoad(120.0, 1.0, 0.4, 1400.0))
    b = j2951_indices(t100, 1.02 * v100, v100, RoadLoad(120.0, 1.0, 0.4, 1400.0))
    assert b.ER_pct == pytest.approx(a.ER_pct, rel=1e-9)
    assert b.IWR_pct == pytest.approx(a.IWR_pct, rel=1e-9)
