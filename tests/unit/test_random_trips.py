"""Random RDE-like trips: validity, dynamics near the bounds, reproducibility."""

import numpy as np
import pytest

from engine_sim.cycles import load_csv_profile
from engine_sim.cycles.random_trip import TripGenerationError, random_trip, write_trip_csv

N_TRIPS = 100


def _ratios(severity):
    va, rpa, ok = [], [], []
    for seed in range(N_TRIPS):
        trip, check = random_trip("rde", severity, seed)
        ok.append(check.passed)
        st = check.stats
        va.append(max(st[p]["va_pos95_m2_s3"] / st[p]["va_pos95_limit"] for p in ("urban", "rural", "motorway")))
        rpa.append(min(st[p]["rpa_m_s2"] / st[p]["rpa_limit"] for p in ("urban", "rural", "motorway")))
    return np.array(ok), np.array(va), np.array(rpa)


@pytest.mark.parametrize("severity", ["soft", "normal", "aggressive"])
def test_hundred_trips_pass(severity):
    ok, va, rpa = _ratios(severity)
    assert ok.all()
    assert va.max() <= 1.0 and rpa.min() >= 1.0
    if severity == "aggressive":  # near the upper v·a_pos[95] bound
        assert np.median(va) > 0.85
    if severity == "soft":  # near the lower RPA bound, well below the v·a_pos[95] bound
        assert np.median(rpa) < 1.25 and np.median(va) < 0.6


def test_same_seed_same_trip():
    a, _ = random_trip("rde", "normal", 7)
    b, _ = random_trip("rde", "normal", 7)
    c, _ = random_trip("rde", "normal", 8)
    assert np.array_equal(a.v_mps, b.v_mps) and not np.array_equal(a.v_mps, c.v_mps)


def test_lab_trip_and_csv_roundtrip(tmp_path):
    trip, check = random_trip("lab", "aggressive", 1)
    assert check.passed and 15 <= trip.duration_s / 60 <= 25
    p = tmp_path / "trip.csv"
    write_trip_csv(trip, p)
    back = load_csv_profile(p)
    assert np.allclose(back.v_mps, trip.v_mps, atol=0.05 / 3.6)


def test_bad_arguments():
    with pytest.raises(ValueError, match="severity"):
        random_trip("rde", "wild", 0)
    with pytest.raises(TripGenerationError, match="last draw failed: "):
        _no_draws()


def _no_draws():
    # zero draws allowed: the generator must say why it could not emit a trip
    random_trip("rde", "normal", 0, max_attempts=0)
