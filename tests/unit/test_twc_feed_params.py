"""Three-way catalyst: bench feed by element balance and the catalyst file schema."""

from pathlib import Path

import pytest

from engine_sim.aftertreatment.chemistry import I_CO, I_O2, SPECIES
from engine_sim.aftertreatment.feed import exhaust_mole_fractions, feed_mole_fractions, lambda_of_mole_fractions
from engine_sim.aftertreatment.twc_params import load_catalyst
from engine_sim.config import ConfigError

CAT = "configs/aftertreatment/twc_2brick_pdrh.yaml"


@pytest.mark.parametrize("lam", [0.95, 0.97, 1.0, 1.03, 1.1])
def test_feed_recovers_lambda_and_sums_to_one(lam):
    x = feed_mole_fractions(lam, 6000.0, 1000.0, 1500.0, 0.1)
    assert x.sum() == pytest.approx(1.0)
    assert lambda_of_mole_fractions(x) == pytest.approx(lam, rel=1e-9)
    assert (x >= 0).all()


def test_stoichiometric_feed_is_redox_neutral():
    x = feed_mole_fractions(1.0, 6000.0, 1000.0, 1500.0, 0.0)
    d = dict(zip(SPECIES, x))
    assert d["O2"] == pytest.approx((d["CO"] + d["H2"] + 9 * d["C3H6"] - d["NO"]) / 2, rel=1e-9)


def test_rich_feed_carries_the_deficit_as_co():
    x1, x97 = feed_mole_fractions(1.0, 6000.0, 1000.0, 1500.0), feed_mole_fractions(0.97, 6000.0, 1000.0, 1500.0)
    assert x97[I_CO] > 2 * x1[I_CO]
    assert x97[I_O2] == pytest.approx(x1[I_O2], rel=0.05)


def test_exhaust_from_bus_values_keeps_the_given_pollutants():
    x = exhaust_mole_fractions(1.02, 4000e-6, 800e-6, 1500e-6)
    assert x[I_CO] == pytest.approx(4000e-6, rel=1e-9)
    assert lambda_of_mole_fractions(x) == pytest.approx(1.02, rel=1e-9)


def test_default_catalyst_is_table_3_4():
    spec = load_catalyst(CAT)
    b1, b2 = spec.bricks
    assert (b1.length_m, b2.length_m, b1.cell_density_cpsi, b2.cell_density_cpsi) == (0.084, 0.090, 600, 400)
    assert spec.fresh_to_aged_surface_ratio == 10.47
    assert spec.variant("100").loading_factor == 0.85 and spec.variant("100").condition == "aged"
    assert spec.surface_factor(b1) == pytest.approx(1047.0)


def test_unknown_key_is_located(tmp_path):
    text = Path(CAT).read_text().replace("    tortuosity: 3.0 ", "    tortuosty: 3.0 ", 1)
    p = tmp_path / "cat.yaml"
    p.write_text(text)
    with pytest.raises(ConfigError) as e:
        load_catalyst(p)
    msg = str(e.value)
    assert "bricks.0.tortuosty" in msg and "tortuosity" in msg and "cat.yaml:" in msg


def test_unknown_loading_variant_lists_the_known_ones():
    spec = load_catalyst(CAT)
    with pytest.raises(ValueError, match=r"no loading factor for 120 g/ft3 .*known: 100, 140, 170"):
        spec.variant("120")


def test_wall_thicker_than_the_pitch_is_refused(tmp_path):
    text = Path(CAT).read_text().replace("wall_thickness_m: 88.9e-6", "wall_thickness_m: 0.9e-3", 1).replace(
        "cell_density_cpsi: 600", "cell_density_cpsi: 1000", 1)
    p = tmp_path / "cat.yaml"
    p.write_text(text)
    with pytest.raises(ConfigError, match=r"wall_thickness_m \(0.0009 m\) must be below the cell pitch"):
        load_catalyst(p)
