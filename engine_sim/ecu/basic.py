"""ECU model ``basic``: the torque demand of a production ECU, without the air system.

Runs on the 10 ms task. Modules (thesis 2.1, fig 2.4, reduced to what a torque-
demanded engine needs):

- driver's desired torque from the pedal map (pedal x engine speed -> brake torque);
- idle speed governor: a PI controller on engine speed whose output is a *minimum*
  torque demand (it takes over when the pedal demand falls below it);
- speed limiter: a proportional torque ceiling near the maximum engine speed;
- overrun fuel cut-off: injection off when the demand is negative (pedal released)
  above a cut-off speed for a delay; re-entry below the re-entry speed or on pedal;
- lambda target (constant; the full lambda path is the ``torque_based`` ECU's job).
"""

from __future__ import annotations

from typing import Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, model_validator

from engine_sim.maps import MapSpec, interp2_clamped
from engine_sim.registry import register


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid")


class IdleParams(_Strict):
    speed_rpm: float = Field(gt=300, lt=2000)
    kp_Nm_per_rpm: float = Field(ge=0)
    ki_Nm_per_rpm_s: float = Field(ge=0)
    integrator_max_Nm: float = Field(ge=0)
    integrate_below_rpm_above_idle: float = Field(gt=0, description="integrator runs within this band")


class FuelCutParams(_Strict):
    cut_off_above_rpm: float = Field(gt=0)
    re_entry_below_rpm: float = Field(gt=0)
    delay_s: float = Field(ge=0)
    pedal_threshold: float = Field(ge=0, lt=0.2, description="pedal above this ends the cut-off")

    @model_validator(mode="after")
    def _order(self) -> "FuelCutParams":
        if self.re_entry_below_rpm >= self.cut_off_above_rpm:
            raise ValueError(
                f"re_entry_below_rpm ({self.re_entry_below_rpm:g}) must be below cut_off_above_rpm"
                f" ({self.cut_off_above_rpm:g})"
            )
        return self


class LimiterParams(_Strict):
    max_speed_rpm: float = Field(gt=1000)
    gain_Nm_per_rpm: float = Field(gt=0)


class BasicEcuParams(_Strict):
    """Calibration of the ``basic`` ECU."""

    model: Literal["basic"] = "basic"
    task_period_s: float = Field(default=0.01, gt=1e-3, le=0.1)
    pedal_map: MapSpec = Field(description="x: pedal 0..1, y: engine speed [1/min], values: brake torque [N m]")
    idle: IdleParams
    fuel_cut: FuelCutParams
    speed_limiter: LimiterParams
    lambda_target: float = Field(default=1.0, gt=0.6, lt=1.6)

    @model_validator(mode="after")
    def _pedal_axis(self) -> "BasicEcuParams":
        x = self.pedal_map.x
        if x[0] > 0.0 or x[-1] < 1.0:
            raise ValueError(f"pedal_map.x: pedal axis must span 0..1 (got {x[0]:g}..{x[-1]:g})")
        return self


class BasicEcu:
    """Torque-demand ECU for the ``map`` engine (and any engine that takes a torque request)."""

    reads = ("driver.pedal_accel", "sensor.n_engine_rpm")
    writes = ("actuator.torque_request_Nm", "actuator.fuel_cut", "actuator.lambda_target")

    def __init__(self, params: BasicEcuParams):
        self.params = params
        pm = params.pedal_map
        self._px = np.asarray(pm.x, float)
        self._py = np.asarray(pm.y, float)
        self._pz = np.asarray(pm.values, float)
        self.idle_integrator_Nm = 0.0
        self.cut_timer_s = 0.0
        self.fuel_cut = False
        self.torque_pedal_Nm = 0.0
        self.torque_idle_Nm = 0.0

    def desired_torque_Nm(self, pedal: float, n_rpm: float) -> float:
        """Driver's desired brake torque from the pedal map [N m]."""
        return interp2_clamped(self._px, self._py, self._pz, pedal, n_rpm)

    def step(self, dt_s: float, sensor, driver, act) -> None:
        P = self.params
        n = sensor.n_engine_rpm
        pedal = driver.pedal_accel
        t_pedal = self.desired_torque_Nm(pedal, n)
        # idle governor (minimum torque demand)
        e = P.idle.speed_rpm - n
        if n < P.idle.speed_rpm + P.idle.integrate_below_rpm_above_idle and pedal <= P.fuel_cut.pedal_threshold:
            self.idle_integrator_Nm = min(max(self.idle_integrator_Nm + P.idle.ki_Nm_per_rpm_s * e * dt_s, 0.0),
                                          P.idle.integrator_max_Nm)
        t_idle = P.idle.kp_Nm_per_rpm * e + self.idle_integrator_Nm
        request = max(t_pedal, t_idle)
        # speed limiter
        ceiling = P.speed_limiter.gain_Nm_per_rpm * (P.speed_limiter.max_speed_rpm - n)
        if request > ceiling:
            request = ceiling
        # overrun fuel cut-off
        fc = P.fuel_cut
        if self.fuel_cut:
            if n < fc.re_entry_below_rpm or pedal > fc.pedal_threshold or t_idle >= t_pedal:
                self.fuel_cut = False
                self.cut_timer_s = 0.0
        else:
            if request < 0.0 and n > fc.cut_off_above_rpm and pedal <= fc.pedal_threshold:
                self.cut_timer_s += dt_s
                if self.cut_timer_s >= fc.delay_s:
                    self.fuel_cut = True
            else:
                self.cut_timer_s = 0.0
        if n > P.speed_limiter.max_speed_rpm + 100.0:
            cut = True  # hard limiter: injection off above the limit
        else:
            cut = self.fuel_cut
        self.torque_pedal_Nm = t_pedal
        self.torque_idle_Nm = t_idle
        act.torque_request_Nm = request
        act.fuel_cut = 1.0 if cut else 0.0
        act.lambda_target = P.lambda_target


@register("ecu", "basic", BasicEcuParams,
          "torque demand from the pedal map, idle governor, speed limiter, overrun fuel cut-off")
def build_basic_ecu(params: BasicEcuParams, ctx) -> BasicEcu:
    return BasicEcu(params)
