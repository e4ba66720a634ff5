"""Fitting kinetics to light-off curves: synthetic curves with known parameters plus noise
are fitted back (thesis 3.7.2) and the aged -> fresh step fits only the F_CatGeo ratio (3.7.3)."""

from pathlib import Path

import numpy as np
import pytest

from engine_sim.aftertreatment.fit import (fit_parameters, fit_surface_ratio, read_measurement_csv,
                                           synthetic_measurement)
from engine_sim.aftertreatment.twc_params import CatalystSpec, load_catalyst

CAT = Path(__file__).resolve().parents[2] / "configs/aftertreatment/twc_2brick_pdrh.yaml"
NAMES = ["kinetics.reactions.co_oxidation.A", "kinetics.reactions.c3h6_oxidation.A",
         "kinetics.reactions.no_co_reduction.A"]
NOISE = 0.01  # standard deviation of the conversion noise [-]
#: stated tolerance: fitted pre-exponentials within 15 % of the generating ones
TOL_REL = 0.15


@pytest.fixture(scope="module")
def aged():
    spec = load_catalyst(CAT).variant("aged")
    # a coarser bench step keeps the fit fast; the ramp stays 0.4 K/s
    return spec.model_copy(update={"bench": spec.bench.model_copy(update={"dt_s": 2.0})})


def _perturbed(spec, factors):
    d = spec.model_dump()
    for (name, f) in zip(NAMES, factors):
        d["kinetics"]["reactions"][name.split(".")[2]]["A"] *= f
    return CatalystSpec.model_validate(d)


def test_known_parameters_are_fitted_back(aged, tmp_path):
    T = np.arange(480.0, 800.0, 5.0)
    meas = synthetic_measurement(aged, T, noise=NOISE, seed=3)
    meas = read_measurement_csv(meas.to_csv(tmp_path / "lightoff.csv"))  # through the CSV format
    start = _perturbed(aged, (4.0, 0.3, 3.0))
    res = fit_parameters(start, meas, NAMES)
    truth = aged.model_dump()
    for name in NAMES:
        true = truth["kinetics"]["reactions"][name.split(".")[2]]["A"]
        assert res.fitted[name] == pytest.approx(true, rel=TOL_REL), name
    assert res.rms < 1.5 * NOISE < res.rms_initial


def test_aged_to_fresh_step_fits_only_the_surface_ratio(aged):
    T = np.arange(450.0, 760.0, 5.0)
    meas_fresh = synthetic_measurement(aged.variant("fresh"), T, noise=NOISE, seed=4)
    start = aged.model_copy(update={"fresh_to_aged_surface_ratio": 4.0})
    res = fit_surface_ratio(start, meas_fresh)
    assert res.names == ["fresh_to_aged_surface_ratio"]
    assert res.fitted["fresh_to_aged_surface_ratio"] == pytest.approx(10.47, rel=0.05)


def test_cli_fit_writes_a_loadable_yaml(aged, tmp_path):
    from typer.testing import CliRunner

    from vcal_cli.main import app

    cat = tmp_path / "cat.yaml"
    from engine_sim.aftertreatment.fit import dump_catalyst_yaml

    cat.write_text(dump_catalyst_yaml(_perturbed(aged, (2.0, 1.0, 1.0))))
    csv = synthetic_measurement(aged, np.arange(500.0, 760.0, 10.0), noise=0.0).to_csv(tmp_path / "m.csv")
    out = tmp_path / "fitted.yaml"
    r = CliRunner().invoke(app, ["catalyst", "fit", str(cat), "--meas", str(csv), "-o", str(out),
                                 "--params", NAMES[0]])
    assert r.exit_code == 0, r.output
    assert "rms residual" in r.output
    fitted = load_catalyst(out)
    true = aged.kinetics.reactions["co_oxidation"].A
    assert fitted.kinetics.reactions["co_oxidation"].A == pytest.approx(true, rel=0.05)


def test_unknown_parameter_name_is_reported(aged):
    meas = synthetic_measurement(aged, np.array([600.0, 650.0]))
    with pytest.raises(ValueError, match="unknown parameter 'kinetics.reactions.co_oxidaton.A'"):
        fit_parameters(aged, meas, ["kinetics.reactions.co_oxidaton.A"])
