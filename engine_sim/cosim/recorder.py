"""Recorder: pre-allocated arrays, one row per ECU tick, filled without Python objects."""

from __future__ import annotations

import numpy as np

from engine_sim.signals import SIGNALS, Buses
from engine_sim.vehicle import driveline as dl

#: driveline state channels kept in the results: (state index, name, unit, description)
DRIVELINE_CHANNELS: tuple[tuple[int, str, str, str], ...] = (
    (dl.ST_X, "distance_m", "m", "distance driven"),
    (dl.ST_OMEGA_W, "omega_wheel_rad_s", "rad/s", "wheel speed"),
    (dl.ST_T_CLUTCH, "torque_clutch_Nm", "N*m", "torque through the clutch"),
    (dl.ST_T_DAMPER, "torque_damper_Nm", "N*m", "torque through the torsional damper"),
    (dl.ST_F_TIRE, "force_tire_N", "N", "longitudinal force of the driven tires on the body"),
    (dl.ST_CLUTCH_LOCKED, "clutch_locked", "1", "1 = clutch stuck, 0 = slipping"),
    (dl.ST_TIRE_LOCKED, "tire_grip", "1", "1 = tires gripping, 0 = spinning or locked"),
    (dl.ST_E_ENGINE, "energy_engine_J", "J", "cumulative engine work at the crankshaft"),
    (dl.ST_E_TIRE_POS, "energy_traction_pos_J", "J", "cumulative positive traction work at the tires"),
    (dl.ST_E_TIRE_NEG, "energy_traction_neg_J", "J", "cumulative negative traction work at the tires"),
    (dl.ST_E_BRAKE, "energy_brake_J", "J", "cumulative brake dissipation"),
    (dl.ST_E_CLUTCH, "energy_clutch_J", "J", "cumulative clutch slip dissipation"),
    (dl.ST_E_GEARLOSS, "energy_gear_loss_J", "J", "cumulative gearbox and final drive losses"),
    (dl.ST_E_RESIST, "energy_road_load_J", "J", "cumulative work against rolling, drag and slope"),
    (dl.ST_E_DAMPER, "energy_damper_J", "J", "cumulative damper dissipation"),
)


class Recorder:
    """Rows of bus signals and driveline states on the ECU grid."""

    def __init__(self, n_ticks: int, dt_s: float, buses: Buses, vehicle, produced: frozenset[str]):
        self.dt_s = dt_s
        self.n = 0
        self._capacity = n_ticks
        self._sources = []
        self.names: list[str] = []
        self.units: list[str] = []
        self.descriptions: list[str] = []
        for s in SIGNALS:
            if s.key not in produced:
                continue  # a signal no model of this run writes is not recorded
            self._sources.append((getattr(buses, s.bus), s.name))
            self.names.append(s.name)
            self.units.append(s.unit)
            self.descriptions.append(s.description)
        self.bus_data = np.zeros((n_ticks, len(self._sources)))
        self.fuel_kg = np.zeros(n_ticks)
        self._state = vehicle.state
        self._state_idx = np.array([c[0] for c in DRIVELINE_CHANNELS])
        self.state_data = np.zeros((n_ticks, len(DRIVELINE_CHANNELS)))

    def record(self, k: int, fuel_kg: float) -> None:
        self.bus_data[k] = [getattr(bus, name) for bus, name in self._sources]
        self.state_data[k] = self._state[self._state_idx]
        self.fuel_kg[k] = fuel_kg
        self.n = k + 1

    def truncate(self, n: int) -> None:
        self.n = min(n, self._capacity)

    def channels(self) -> dict[str, tuple[np.ndarray, str, str]]:
        """All recorded channels: name -> (values over the recorded rows, unit, description)."""
        n = self.n
        out: dict[str, tuple[np.ndarray, str, str]] = {}
        out["time_s"] = (np.arange(n) * self.dt_s, "s", "time on the ECU task grid")
        for j, name in enumerate(self.names):
            if name == "t_s":
                continue
            out[name] = (self.bus_data[:n, j], self.units[j], self.descriptions[j])
        for j, (_i, name, unit, desc) in enumerate(DRIVELINE_CHANNELS):
            out[name] = (self.state_data[:n, j], unit, desc)
        out["fuel_mass_kg"] = (self.fuel_kg[:n], "kg", "cumulative fuel mass")
        return out
