"""`vcal plugins`, `vcal cycles` through the main app, other cycles and the pandas reader."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from engine_sim.config.schema import load_run
from engine_sim.cosim.run import execute_run
from engine_sim.results.h5 import read_results
from vcal_cli.main import app

REPO = Path(__file__).resolve().parents[2]


def test_plugins_lists_every_kind_with_parameters():
    res = CliRunner().invoke(app, ["plugins", "--params"])
    assert res.exit_code == 0, res.output
    for kind, name in (("engine", "map"), ("ecu", "basic"), ("driver", "pi"), ("vehicle", "longitudinal"),
                       ("cycle", "wltc"), ("nox_co", "none"), ("aftertreatment", "none")):
        assert kind in res.stdout and name in res.stdout
    assert "mass_kg" in res.stdout  # a parameter of the vehicle model


def test_plugins_unknown_kind_exit_2():
    res = CliRunner().invoke(app, ["plugins", "gearbox"])
    assert res.exit_code == 2 and "no models of kind 'gearbox'" in res.stderr


def test_cycles_through_main_app(tmp_path):
    res = CliRunner().invoke(app, ["cycles", "show", "wltc_3b", "--plot", str(tmp_path / "w.png")])
    assert res.exit_code == 0, res.output
    assert (tmp_path / "w.png").stat().st_size > 10_000


@pytest.mark.slow
@pytest.mark.parametrize("wltc_class", ["1", "2", "3a"])
def test_other_wltc_classes_run_within_tolerance(wltc_class, tmp_path):
    run = tmp_path / "r.yaml"
    run.write_text(f"base: {REPO / 'configs/runs/wltc3b_warm_map.yaml'}\nrun:\n  name: w{wltc_class}\n"
                   f"cycle:\n  model: wltc\n  wltc_class: '{wltc_class}'\n")
    ro = execute_run(load_run(run), tmp_path / "r.h5")
    assert ro.ok, ro.result.reason
    assert ro.summary["trace_share_within"][0] >= 0.99
    assert abs(ro.summary["distance_km"][0] / ro.summary["cycle_distance_km"][0] - 1) < 0.01


def test_csv_profile_run_and_dataframe(tmp_path):
    """A user CSV profile (here: the first 200 s of the NEDC written out) drives the chain."""
    from engine_sim.cycles import nedc

    c = nedc()
    keep = c.t_s <= 200.0
    csv = tmp_path / "prof.csv"
    rows = ["time_s,speed_kmh,gear"] + [f"{t:g},{v * 3.6:.4f},{g}" for t, v, g in zip(c.t_s[keep], c.v_mps[keep], c.gear[keep])]
    csv.write_text("\n".join(rows) + "\n")
    run = tmp_path / "r.yaml"
    run.write_text(f"base: {REPO / 'configs/runs/nedc_warm_map.yaml'}\nrun:\n  name: csv\n"
                   f"cycle:\n  model: csv\n  path: {csv}\n")
    ro = execute_run(load_run(run), tmp_path / "r.h5")
    assert ro.ok and ro.summary["duration_s"][0] == pytest.approx(200.0)
    assert ro.summary["trace_share_within"][0] >= 0.99
    df = read_results(ro.path).dataframe()
    assert df.index.name == "time_s" and "v_vehicle_mps" in df.columns
    assert np.isclose(df.index[-1], 200.0)
