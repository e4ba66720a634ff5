"""Study files: designs, variant building and hashing, validation errors located in the study."""

from __future__ import annotations

import textwrap
from pathlib import Path

import numpy as np
import pytest

from engine_sim.config import ConfigError
from engine_sim.sweep import design as doe
from engine_sim.sweep import load_study, variant_hash

REPO = Path(__file__).resolve().parents[2]
BASE = REPO / "configs" / "runs" / "nedc_warm_map.yaml"


def _study(tmp_path: Path, body: str, name: str = "study.yaml") -> Path:
    path = tmp_path / name
    path.write_text(f"study:\n  name: t\n  base_run: {BASE}\n  overrides:\n    run.duration_s: 20\n"
                    + textwrap.dedent(body))
    return path


def _line_of(path: Path, needle: str) -> int:
    return next(k for k, line in enumerate(path.read_text().splitlines(), 1) if needle in line)


# --------------------------------------------------------------------------- designs


def test_saltelli_rows_are_a_ab_b_blocks():
    d, n = 3, 8
    rows = doe.saltelli_sobol(n, d, seed=1)
    assert rows.shape == (n * (d + 2), d)
    blocks = rows.reshape(n, d + 2, d)
    a, b = blocks[:, 0], blocks[:, -1]
    for i in range(d):
        expected = a.copy()
        expected[:, i] = b[:, i]
        np.testing.assert_array_equal(blocks[:, i + 1], expected)
    assert ((rows >= 0) & (rows < 1)).all()


def test_saltelli_needs_power_of_two():
    with pytest.raises(ValueError, match="power of 2 \\(got 6\\)"):
        doe.saltelli_sobol(6, 2, seed=0)


def test_latin_hypercube_has_one_point_per_stratum():
    u = doe.latin_hypercube(10, 3, seed=4)
    for j in range(3):
        assert sorted(np.floor(u[:, j] * 10).astype(int)) == list(range(10))


def test_values_from_unit_coordinates():
    assert doe.value_from_unit(0.0, levels=[1, 2, 3]) == 1
    assert doe.value_from_unit(0.999, levels=[1, 2, 3]) == 3
    assert doe.value_from_unit(0.5, lo=10.0, hi=20.0) == 15.0
    assert doe.value_from_unit(0.5, lo=1.0, hi=100.0, distribution="log_uniform") == pytest.approx(10.0, rel=1e-12)
    assert doe.range_levels(1.0, 100.0, 3, "log_uniform") == pytest.approx([1.0, 10.0, 100.0])


def test_hash_is_canonical():
    assert variant_hash({"a": {"x": 1, "y": 2}}) == variant_hash({"a": {"y": 2, "x": 1}})
    assert variant_hash({"a": 1}) != variant_hash({"a": 2})
    assert len(variant_hash({})) == 16


# --------------------------------------------------------------------------- loading


def test_full_factorial_builds_every_variant(tmp_path):
    path = _study(tmp_path, """
        factors:
          - path: ecu.lambda_target
            levels: [0.97, 1.03]
          - path: vehicle.mass_kg
            range: [1300, 1500]
            n_levels: 3
        design: {kind: full_factorial}
        responses: [co2_g_per_km]
        """)
    st = load_study(path)
    assert len(st.points) == 6 and st.n_variants == 6
    assert [p.values["vehicle.mass_kg"] for p in st.points[:3]] == [1300.0, 1400.0, 1500.0]
    p = st.points[4]
    tree = st.trees[p.hash]
    assert tree["ecu"]["lambda_target"] == 1.03 and tree["vehicle"]["mass_kg"] == 1400.0
    assert tree["run"]["duration_s"] == 20  # study override in every variant
    assert variant_hash(tree) == p.hash


def test_duplicate_points_are_one_variant(tmp_path):
    path = _study(tmp_path, """
        design:
          kind: list
          variants:
            - {ecu.lambda_target: 1.0}
            - {ecu.lambda_target: 0.98}
            - {ecu.lambda_target: 1.0}
        responses: [co2_g_per_km]
        """)
    st = load_study(path)
    assert len(st.points) == 3 and st.n_variants == 2
    assert st.points[0].hash == st.points[2].hash


def test_sobol_and_lhs_sizes(tmp_path):
    body = """
        factors:
          - path: ecu.lambda_target
            range: [0.95, 1.05]
          - path: vehicle.mass_kg
            range: [1300, 1500]
          - path: cycle.model
            levels: [nedc]
        design: {kind: %s, samples: %d, seed: 3}
        responses: [co2_g_per_km]
        """
    st = load_study(_study(tmp_path, body % ("sobol", 4), "s.yaml"), check_responses=False)
    assert len(st.points) == 4 * (3 + 2)
    lam = np.array([p.values["ecu.lambda_target"] for p in st.points])
    assert ((lam >= 0.95) & (lam <= 1.05)).all()
    st = load_study(_study(tmp_path, body % ("lhs", 7), "l.yaml"), check_responses=False)
    assert len(st.points) == 7 and st.points[0].unit is not None


# --------------------------------------------------------------------------- errors


def _error(path: Path) -> str:
    with pytest.raises(ConfigError) as info:
        load_study(path)
    text = str(info.value)
    assert len(text.splitlines()) == 1, text
    return text


def test_unknown_factor_path_is_named(tmp_path):
    path = _study(tmp_path, """
        factors:
          - path: ecu.lambda_targt
            levels: [1.0]
        design: {kind: full_factorial}
        responses: [co2_g_per_km]
        """)
    text = _error(path)
    assert text.startswith(f"{path}:{_line_of(path, 'lambda_targt')}: factors.0.path: ")
    assert "factor 'ecu.lambda_targt' is not in the base configuration" in text
    assert "did you mean 'lambda_target'?" in text


def test_level_failing_the_schema_is_located_at_the_level(tmp_path):
    path = _study(tmp_path, """
        factors:
          - path: vehicle.mass_kg
            levels:
              - 1400
              - -5
        design: {kind: full_factorial}
        responses: [co2_g_per_km]
        """)
    text = _error(path)
    assert text.startswith(f"{path}:{_line_of(path, '- -5')}: factors.0.levels.1: ")
    assert "level -5 of vehicle.mass_kg fails the run schema: vehicle.mass_kg: must be > 100 (got -5)" in text


def test_cross_field_failure_names_the_factor(tmp_path):
    path = _study(tmp_path, """
        factors:
          - path: ecu.fuel_cut.cut_off_above_rpm
            levels: [1300, 1000]
        design: {kind: full_factorial}
        responses: [co2_g_per_km]
        """)
    text = _error(path)
    assert "factors.0.levels.1: level 1000 of ecu.fuel_cut.cut_off_above_rpm fails the run schema: ecu.fuel_cut:" in text
    assert "re_entry_below_rpm (1050) must be below cut_off_above_rpm (1000)" in text


@pytest.mark.parametrize("body, needle, message", [
    ("design:\n  kind: list\n  variants: []\nresponses: [co2_g_per_km]\n", "variants: []",
     "design.variants: the design has no variants"),
    ("factors: []\ndesign: {kind: full_factorial}\nresponses: [co2_g_per_km]\n", "factors: []",
     "factors: the design has no variants: a 'full_factorial' design needs at least one factor"),
])
def test_empty_design(tmp_path, body, needle, message):
    path = _study(tmp_path, body)
    text = _error(path)
    assert text.startswith(f"{path}:{_line_of(path, needle)}: {message}"), text


@pytest.mark.parametrize("body, needle, pattern", [
    ("factors:\n  - {path: ecu.lambda_target, levels: [1.0]}\ndesign: {kind: full_factorial}\nresponses: [co2_g_km]\n",
     "responses:", r"responses\.0: unknown response 'co2_g_km' \(not a KPI of the run summary\); did you mean 'co2_g_per_km'\?"),
    ("factors:\n  - {path: ecu.lambda_target, levels: [1.0]}\ndesign: {kind: sobol, samples: 6}\nresponses: [co2_g_per_km]\n",
     "design:", r"design: sobol: samples must be a power of 2 \(got 6; use 4 or 8\)"),
    ("factors:\n  - {path: ecu.lambda_target, levels: [1.0]}\ndesign: {kind: full_factorial, sampels: 3}\nresponses: [co2_g_per_km]\n",
     "design:", r"design\.sampels: unknown key; did you mean 'samples'\?"),
    ("factors:\n  - {path: vehicle.mass_kg, range: [1300, 1500]}\ndesign: {kind: full_factorial}\nresponses: [co2_g_per_km]\n",
     "range:", r"factors\.0\.range: a range factor in a full_factorial design needs n_levels"),
    ("factors:\n  - {path: vehicle.mass_kg, range: [1500, 1300]}\ndesign: {kind: lhs, samples: 4}\nresponses: [co2_g_per_km]\n",
     "range:", r"factors\.0: range: high \(1300\) must be above low \(1500\)"),
])
def test_study_schema_errors(tmp_path, body, needle, pattern):
    import re

    path = _study(tmp_path, body)
    text = _error(path)
    assert text.startswith(f"{path}:{_line_of(path, needle)}: "), text
    assert re.search(pattern, text), text


def test_missing_base_run(tmp_path):
    path = tmp_path / "s.yaml"
    path.write_text("study:\n  name: t\n  base_run: nosuch.yaml\nfactors: []\ndesign: {kind: full_factorial}\n"
                    "responses: [co2_g_per_km]\n")
    text = _error(path)
    assert text.startswith(f"{path}:3: study.base_run: base run 'nosuch.yaml' not found"), text


def test_unknown_path_in_a_list_design_is_located_at_its_variant(tmp_path):
    path = _study(tmp_path, """
        design:
          kind: list
          variants:
            - {ecu.lambda_target: 1.0}
            - {ecu.lambda_target: 1.0, vehicle.mas_kg: 1400}
        responses: [co2_g_per_km]
        """)
    text = _error(path)
    assert text.startswith(f"{path}:{_line_of(path, 'mas_kg')}: design.variants.1.vehicle.mas_kg: "
                           "factor 'vehicle.mas_kg' is not in the base configuration"), text
    assert "did you mean 'mass_kg'?" in text
