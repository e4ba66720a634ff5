"""``--mode coupled`` (default): a results file of a coupled run against the measurement."""

from __future__ import annotations

import numpy as np
import yaml

from engine_sim.measure import MappedMeasurement, apply_channel_map, read_measurement, signal_units


def load_for_result(result, meas_path, cmap) -> MappedMeasurement:
    """The measurement mapped onto the result's time grid (in the result's units)."""
    meas = read_measurement(meas_path, cmap.time.channel, cmap.time.unit)
    units = signal_units()
    units.update(result.units)
    return apply_channel_map(meas, cmap, grid=result.timeseries["time_s"], units=units)


def sim_signals(result, mapped: MappedMeasurement) -> dict[str, np.ndarray]:
    """The result's time series on the span the measurement covers."""
    idx = mapped.grid_index
    return {k: v[idx] for k, v in result.timeseries.items() if v.shape == result.timeseries["time_s"].shape}


def run_context(result) -> tuple[dict, float | None]:
    """The result's resolved configuration tree and its CO2 per fuel mass (carbon balance)."""
    tree = yaml.safe_load(result.config_yaml) or {}
    fuel, co2 = result.summary.get("fuel_mass_g"), result.summary.get("co2_g")
    return tree, (co2 / fuel if fuel and co2 else None)
