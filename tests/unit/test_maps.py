"""Unit tests of engine_sim/maps.py: compiled look-ups, YAML specs and their checks.

Every expected number is worked out by hand in the comment beside it.
"""

from __future__ import annotations

import numpy as np
import pytest
from pydantic import ValidationError

from engine_sim.maps import Curve, CurveSpec, Map2D, MapSpec, interp1_clamped, interp2_clamped

# A curve with unequal intervals, so that a wrong bracket gives a wrong number.
X1 = np.array([0.0, 1.0, 3.0, 7.0])
Y1 = np.array([10.0, 20.0, 0.0, 40.0])

# A 3 x 3 map z(x, y), rows per x breakpoint; no plane fits it, so bilinear is testable.
X2 = np.array([1000.0, 2000.0, 4000.0])
Y2 = np.array([0.0, 0.5, 1.0])
Z2 = np.array([
    [0.0, 10.0, 30.0],   # x = 1000
    [5.0, 20.0, 60.0],   # x = 2000
    [9.0, 25.0, 100.0],  # x = 4000
])


# --------------------------------------------------------------------------- interp1_clamped


@pytest.mark.parametrize("x, y", [(0.0, 10.0), (1.0, 20.0), (3.0, 0.0), (7.0, 40.0)])
def test_interp1_at_breakpoints_returns_table_values(x, y):
    assert interp1_clamped(X1, Y1, x) == y


@pytest.mark.parametrize(
    "x, y",
    [
        (0.25, 12.5),  # 10 + 0.25 * (20 - 10) = 12.5
        (2.5, 5.0),    # w = (2.5 - 1) / 2 = 0.75: 20 + 0.75 * (0 - 20) = 5.0
        (6.0, 30.0),   # w = (6 - 3) / 4 = 0.75: 0 + 0.75 * 40 = 30.0
    ],
)
def test_interp1_between_breakpoints_is_linear(x, y):
    assert interp1_clamped(X1, Y1, x) == pytest.approx(y, rel=1e-12)


@pytest.mark.parametrize("x, y", [(-5.0, 10.0), (-1e9, 10.0), (7.5, 40.0), (1e9, 40.0)])
def test_interp1_clamps_outside_the_axis(x, y):
    assert interp1_clamped(X1, Y1, x) == y


# --------------------------------------------------------------------------- interp2_clamped


def test_interp2_at_every_breakpoint_returns_table_values():
    for i, x in enumerate(X2):
        for j, y in enumerate(Y2):
            assert interp2_clamped(X2, Y2, Z2, x, y) == Z2[i, j]


def test_interp2_between_breakpoints_is_bilinear():
    # x = 2500 lies in [2000, 4000]: wx = 500 / 2000 = 0.25
    # y = 0.8 lies in [0.5, 1.0]:    wy = 0.3 / 0.5 = 0.6
    # row x=2000: 20 + 0.6 * (60 - 20) = 44.0 ; row x=4000: 25 + 0.6 * (100 - 25) = 70.0
    # z = 0.75 * 44.0 + 0.25 * 70.0 = 33.0 + 17.5 = 50.5
    assert interp2_clamped(X2, Y2, Z2, 2500.0, 0.8) == pytest.approx(50.5, rel=1e-12)


def test_interp2_on_an_edge_is_linear_in_the_other_axis():
    # x = 1500 (wx = 0.5) on y = 0.5: 0.5 * 10 + 0.5 * 20 = 15.0
    assert interp2_clamped(X2, Y2, Z2, 1500.0, 0.5) == pytest.approx(15.0, rel=1e-12)


@pytest.mark.parametrize(
    "x, y, z",
    [
        (500.0, -1.0, 0.0),     # below both axes: corner z[0, 0]
        (9000.0, 2.0, 100.0),   # above both: corner z[2, 2]
        (500.0, 0.75, 20.0),    # x clamped to 1000: 10 + 0.5 * (30 - 10) = 20.0
        (3000.0, 5.0, 80.0),    # y clamped to 1.0, x=3000 halfway 2000..4000: (60 + 100) / 2 = 80.0
        (9000.0, 0.25, 17.0),   # x clamped to 4000, y halfway 0..0.5: (9 + 25) / 2 = 17.0
    ],
)
def test_interp2_clamps_outside_the_axes(x, y, z):
    assert interp2_clamped(X2, Y2, Z2, x, y) == pytest.approx(z, rel=1e-12)


# --------------------------------------------------------------------------- CurveSpec / MapSpec


def located(exc_info) -> str:
    """Every error of a ValidationError as 'path: message', the way the config loader shows it."""
    return "\n".join(
        f"{'.'.join(map(str, e['loc']))}: {e['msg'].removeprefix('Value error, ')}"
        for e in exc_info.value.errors()
    )


def test_curve_spec_builds_a_working_curve():
    c = CurveSpec(x=[0.0, 2.0], values=[1.0, 5.0]).build()
    assert isinstance(c, Curve)
    assert c(0.5) == pytest.approx(2.0)  # 1 + 0.25 * 4 = 2.0


def test_curve_spec_rejects_a_non_increasing_axis_naming_both_numbers_and_the_index():
    with pytest.raises(ValidationError) as exc:
        CurveSpec(x=[1000, 2500, 2000, 3000], values=[1, 2, 3, 4])
    assert "x: axis must be strictly increasing (2000 after 2500 at index 2)" in located(exc)


def test_curve_spec_rejects_a_repeated_breakpoint():
    with pytest.raises(ValidationError, match=r"\(1\.5 after 1\.5 at index 1\)"):
        CurveSpec(x=[1.5, 1.5], values=[1, 2])


def test_curve_spec_rejects_a_one_point_axis():
    with pytest.raises(ValidationError) as exc:
        CurveSpec(x=[1.0], values=[1.0])
    assert "x: an axis needs at least 2 breakpoints (got 1)" in located(exc)


def test_curve_spec_rejects_wrong_number_of_values():
    with pytest.raises(ValidationError, match=r"values: expected 3 values \(one per x breakpoint\), got 2"):
        CurveSpec(x=[0, 1, 2], values=[1, 2])


def test_curve_spec_rejects_unknown_keys():
    with pytest.raises(ValidationError, match="y"):
        CurveSpec(x=[0, 1], values=[1, 2], y=[0, 1])


def test_map_spec_builds_a_working_map():
    m = MapSpec(x=list(X2), y=list(Y2), values=Z2.tolist()).build()
    assert isinstance(m, Map2D)
    assert m(2500.0, 0.8) == pytest.approx(50.5)  # as in the bilinear test above


def test_map_spec_rejects_a_non_increasing_y_axis_naming_it():
    with pytest.raises(ValidationError) as exc:
        MapSpec(x=[0, 1], y=[0.0, 0.5, 0.4], values=[[0, 0, 0], [0, 0, 0]])
    assert "y: axis must be strictly increasing (0.4 after 0.5 at index 2)" in located(exc)


def test_map_spec_rejects_a_non_increasing_x_axis_naming_it():
    with pytest.raises(ValidationError) as exc:
        MapSpec(x=[3, 2], y=[0, 1], values=[[0, 0], [0, 0]])
    assert "x: axis must be strictly increasing (2 after 3 at index 1)" in located(exc)


def test_map_spec_rejects_wrong_number_of_rows():
    with pytest.raises(ValidationError, match=r"values: expected 3 rows \(one per x breakpoint\), got 2"):
        MapSpec(x=[0, 1, 2], y=[0, 1], values=[[0, 0], [0, 0]])


def test_map_spec_rejects_a_short_row_naming_its_index():
    with pytest.raises(ValidationError,
                       match=r"values: row 1 has 1 values, expected 2 \(one per y breakpoint\)"):
        MapSpec(x=[0, 1, 2], y=[0, 1], values=[[0, 0], [0], [0, 0]])


# --------------------------------------------------------------------------- Curve / Map2D objects


def test_curve_call_and_eval_array_agree_with_hand_values():
    c = Curve(X1, Y1)
    assert c(2.5) == pytest.approx(5.0)
    assert c(np.float32(6.0)) == pytest.approx(30.0)
    # -1 -> 10 (clamped), 0.25 -> 12.5, 2.5 -> 5.0, 6.0 -> 30.0, 8 -> 40 (clamped)
    got = c.eval_array(np.array([-1.0, 0.25, 2.5, 6.0, 8.0]))
    np.testing.assert_allclose(got, [10.0, 12.5, 5.0, 30.0, 40.0], rtol=1e-12)


def test_curve_eval_array_matches_the_compiled_scalar_look_up():
    c = Curve(X1, Y1)
    xs = np.linspace(-2.0, 9.0, 101)
    np.testing.assert_allclose(c.eval_array(xs), [c(x) for x in xs], rtol=1e-12, atol=1e-12)


def test_curve_rejects_mismatched_shapes():
    with pytest.raises(ValueError, match="values must have the shape of x"):
        Curve(np.array([0.0, 1.0]), np.array([0.0, 1.0, 2.0]))


def test_curve_rejects_a_decreasing_axis():
    with pytest.raises(ValueError, match=r"\(0 after 1 at index 1\)"):
        Curve(np.array([1.0, 0.0]), np.array([0.0, 1.0]))


def test_map2d_call_returns_bilinear_and_clamped_values():
    m = Map2D(X2, Y2, Z2)
    assert m(2500.0, 0.8) == pytest.approx(50.5)
    assert m(0.0, 0.0) == 0.0
    assert m(1e5, 1e5) == 100.0


def test_map2d_rejects_a_wrong_shape_naming_the_expected_one():
    with pytest.raises(ValueError, match=r"values must have shape \(3, 3\)"):
        Map2D(X2, Y2, Z2[:, :2])
