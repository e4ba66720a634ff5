"""Study analysis: Pareto fronts, main effects, sensitivity indices, the table and the report."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from engine_sim.sweep import analysis, load_study, read_study, write_study_table
from engine_sim.sweep.report import ReportError, render_report, write_report

REPO = Path(__file__).resolve().parents[2]
BASE = REPO / "configs" / "runs" / "nedc_warm_map.yaml"


def test_pareto_front_minimises_both():
    a = np.array([3.0, 1.0, 2.0, 2.0, np.nan, 4.0])
    b = np.array([1.0, 3.0, 2.0, 2.5, 0.0, 0.5])
    assert analysis.pareto_front(a, b).tolist() == [1, 2, 0, 5]


def test_src_of_a_linear_model():
    rng = np.random.default_rng(0)
    u = rng.random((200, 2))
    y = 3.0 * u[:, 0] + 1.0 * u[:, 1]
    src, r2 = analysis.src_indices(u, y, ["a", "b"])
    assert r2 == pytest.approx(1.0, abs=1e-12)
    # SRC_i = beta_i sigma_i / sigma_y; with equal sigma_i: 3/sqrt(10) and 1/sqrt(10)
    assert src["a"] == pytest.approx(3.0 / math.sqrt(10.0), rel=0.05)
    assert src["b"] == pytest.approx(1.0 / math.sqrt(10.0), rel=0.15)


def _sobol_table(tmp_path: Path, fn, n: int = 64):
    study = tmp_path / "s.yaml"
    study.write_text(f"""study:
  name: synthetic
  base_run: {BASE}
factors:
  - path: ecu.lambda_target
    range: [0.9, 1.1]
  - path: vehicle.mass_kg
    range: [1300, 1500]
design: {{kind: sobol, samples: {n}, seed: 2}}
responses: [co2_g_per_km, trace_rmsse_kmh]
""")
    st = load_study(study, check_responses=False)
    records = {}
    for p in st.points:
        u = np.asarray(p.unit)
        records[p.hash] = {"status": "completed", "error": "", "worker": "w:1",
                           "responses": {"co2_g_per_km": float(fn(u)), "trace_rmsse_kmh": float(1.0 - fn(u))},
                           "units": {"co2_g_per_km": "g/km", "trace_rmsse_kmh": "km/h"}}
    write_study_table(tmp_path / "out", st, records)
    return st, read_study(tmp_path / "out")


def test_sobol_indices_of_an_additive_function(tmp_path):
    # Y = 4 u0 + u1: S1 = ST = 16/17 and 1/17 (independent uniform inputs, variances 16/12 and 1/12)
    st, table = _sobol_table(tmp_path, lambda u: 4.0 * u[0] + u[1], n=128)
    si = analysis.sobol_indices(table, "co2_g_per_km", seed=1)
    assert si["ecu.lambda_target"]["S1"] == pytest.approx(16 / 17, abs=0.08)
    assert si["ecu.lambda_target"]["ST"] == pytest.approx(16 / 17, abs=0.08)
    assert si["vehicle.mass_kg"]["ST"] == pytest.approx(1 / 17, abs=0.03)


def test_table_round_trip_and_report(tmp_path):
    st, table = _sobol_table(tmp_path, lambda u: 4.0 * u[0] + u[1], n=8)
    assert table.n_points == len(st.points) == 8 * 4
    assert table.design == "sobol" and list(table.factors) == ["ecu.lambda_target", "vehicle.mass_kg"]
    np.testing.assert_array_equal(table.factors["vehicle.mass_kg"], [p.values["vehicle.mass_kg"] for p in st.points])
    assert table.units == {"co2_g_per_km": "g/km", "trace_rmsse_kmh": "km/h"}
    text = render_report(table)
    for needle in ("Main effects", "Sobol' indices", "Pareto front: co2_g_per_km vs trace_rmsse_kmh", "data:image/png;base64,"):
        assert needle in text
    assert "<script" not in text and "http" not in text.split("<body>")[1]  # self-contained
    path = write_report(tmp_path / "out")
    assert path.read_text() == text
    with pytest.raises(ReportError, match="'nox' is not a response of this study"):
        render_report(table, ("co2_g_per_km", "nox"))
    with pytest.raises(ReportError, match="no study.h5 here"):
        write_report(tmp_path)


def test_main_effects_and_variance_shares_of_a_factorial(tmp_path):
    study = tmp_path / "f.yaml"
    study.write_text(f"""study:
  name: ff
  base_run: {BASE}
factors:
  - {{path: ecu.lambda_target, levels: [0.95, 1.0, 1.05]}}
  - {{path: vehicle.mass_kg, levels: [1300, 1500]}}
design: {{kind: full_factorial}}
responses: [co2_g_per_km]
""")
    st = load_study(study, check_responses=False)
    records = {p.hash: {"status": "completed", "error": "", "units": {},
                        "responses": {"co2_g_per_km": 100.0 * p.values["ecu.lambda_target"] + 0.01 * p.values["vehicle.mass_kg"]}}
               for p in st.points}
    write_study_table(tmp_path / "o", st, records)
    table = read_study(tmp_path / "o" / "study.h5")
    eff = {e.factor: e for e in analysis.main_effects(table, "co2_g_per_km")}
    np.testing.assert_allclose(eff["ecu.lambda_target"].mean, [95.0 + 14.0, 100.0 + 14.0, 105.0 + 14.0])
    np.testing.assert_allclose(eff["vehicle.mass_kg"].mean, [100.0 + 13.0, 100.0 + 15.0])
    sh = analysis.variance_shares(table, "co2_g_per_km")
    # Var of the lambda effect: 5^2 * 2/3; of the mass effect: 1^2; additive, so the shares sum to 1
    assert sh["ecu.lambda_target"] == pytest.approx((50 / 3) / (50 / 3 + 1.0))
    assert sh["ecu.lambda_target"] + sh["vehicle.mass_kg"] == pytest.approx(1.0)
    assert "η²" in render_report(table, None)


def test_lhs_report_has_regression_coefficients(tmp_path):
    study = tmp_path / "l.yaml"
    study.write_text(f"""study:
  name: lhs
  base_run: {BASE}
factors:
  - {{path: ecu.lambda_target, range: [0.9, 1.1]}}
  - {{path: vehicle.mass_kg, range: [1300, 1500], distribution: log_uniform}}
design: {{kind: lhs, samples: 12, seed: 5}}
responses: [co2_g_per_km, trace_rmsse_kmh]
""")
    st = load_study(study, check_responses=False)
    records = {p.hash: {"status": "completed", "error": "", "units": {},
                        "responses": {"co2_g_per_km": 2.0 * p.unit[0], "trace_rmsse_kmh": p.unit[1]}}
               for p in st.points}
    write_study_table(tmp_path / "o", st, records)
    table = read_study(tmp_path / "o")
    src, r2 = analysis.src_indices(table.unit, table.responses["co2_g_per_km"], list(table.factors))
    assert src["ecu.lambda_target"] == pytest.approx(1.0) and r2 == pytest.approx(1.0)
    text = render_report(table)
    assert "Standardised regression coefficients" in text and "SRC²" in text
