"""UN GTR 15 Annex 1: class by PMR (§2), downscaling (§8), capping (§9), against hand values."""

import numpy as np
import pytest

from engine_sim.cycles import wltc
from engine_sim.cycles.gtr15_class import (
    DOWNSCALING, cap_speed_trace, cycle_distance_m, downscale_trace, downscaling_factor,
    power_to_mass_ratio_W_per_kg, required_power_max_kW, wltc_class)


def _v(cls):
    return np.round(wltc(cls).v_mps * 3.6, 1)


@pytest.mark.parametrize("pmr, vmax, cls", [(22.0, 150, "1"), (22.01, 150, "2"), (34.0, 150, "2"),
                                            (34.01, 119.9, "3a"), (34.01, 120.0, "3b")])
def test_class_limits(pmr, vmax, cls):
    assert wltc_class(pmr, vmax) == cls


def test_pmr_hand_example():
    # 170 kW, m_ro 1355 kg: 170000 / (1355 - 75) = 132.8125 W/kg
    assert power_to_mass_ratio_W_per_kg(170.0, 1355.0) == pytest.approx(132.8125)
    with pytest.raises(ValueError, match="75 kg"):
        power_to_mass_ratio_W_per_kg(50.0, 70.0)


def test_downscaling_factor_hand_example():
    # class 2 at second 1574: v = 109.9 km/h, a = 0.36 m/s²; f0 = 260 N, f1 = 0.54, f2 = 0.087,
    # TM = 2950 kg: P = (28574 + 6522.3 + 115480.4 + 120212.0) / 3600 = 75.22 kW
    p = required_power_max_kW("2", 260.0, 0.54, 0.087, 2950.0)
    assert p == pytest.approx((260 * 109.9 + 0.54 * 109.9**2 + 0.087 * 109.9**3 + 1.03 * 2950 * 109.9 * 0.36) / 3600)
    assert p == pytest.approx(75.22, abs=0.01)
    r, f = downscaling_factor("2", 76.0, 260.0, 0.54, 0.087, 2950.0)
    # r = 75.22 / 76 = 0.9897 >= r0 = 0.866: f = 0.606 r - 0.525 = 0.0748 -> 0.075
    assert r == pytest.approx(0.9897, abs=1e-4)
    assert f == 0.075


def test_downscaling_below_r0_and_threshold():
    assert downscaling_factor("3b", 200.0, 100.0, 0.0, 0.02, 1500.0)[1] == 0.0
    # f = a1 r + b1 = 0.010 exactly is not applied (§8.3: only if it exceeds 0.010)
    p = DOWNSCALING["3b"]
    r_needed = (0.010 - p.b1) / p.a1
    p_req = required_power_max_kW("3b", 100.0, 0.0, 0.02, 1500.0)
    assert downscaling_factor("3b", p_req / r_needed, 100.0, 0.0, 0.02, 1500.0)[1] == 0.0


def test_downscaled_trace_hand_values():
    v = _v("3b")
    f = 0.1
    d = downscale_trace(v, "3b", f)
    p = DOWNSCALING["3b"]
    assert np.array_equal(d[: p.t_beg_s + 1], v[: p.t_beg_s + 1])
    assert np.array_equal(d[p.t_end_s + 1:], v[p.t_end_s + 1:])
    # v_dsc(t_max) = v(t_beg) + (v(t_max) - v(t_beg)) (1 - f)
    assert d[p.t_max_s] == pytest.approx(round(v[p.t_beg_s] + (v[p.t_max_s] - v[p.t_beg_s]) * (1 - f), 1))
    assert d.max() == d[p.t_max_s] == 124.2 and np.all(np.round(d * 10) == d * 10)


def test_capping_keeps_distance():
    v = _v("3b")
    c = cap_speed_trace(v, "3b", 110.0)
    assert c.max() == 110.0
    # extra high phase loses d; n_add = round(d / (110/3.6)) samples at v_cap restore it
    lost = cycle_distance_m(v[1477:]) - cycle_distance_m(np.minimum(v, 110.0)[1477:])
    assert c.size - v.size == round(lost / (110 / 3.6))
    assert abs(cycle_distance_m(c) - cycle_distance_m(v)) <= 0.5 * 110 / 3.6
    assert np.array_equal(cap_speed_trace(v, "3b", 140.0), v)


def test_capping_three_phases_class3b_at_60():
    v = _v("3b")
    c = cap_speed_trace(v, "3b", 60.0)
    assert c.max() == 60.0
    assert abs(cycle_distance_m(c) - cycle_distance_m(v)) <= 1.5 * 60 / 3.6
