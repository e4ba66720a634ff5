"""Validation modes (thesis fig 4.2): the coupled run, and each sub-model alone on measured inputs.

- ``coupled`` (:mod:`.coupled`): a results file against the measurement;
- ``ecu`` (:mod:`.ecu`): measured sensors and pedal -> the ECU model -> actuators vs measured;
- ``engine`` (:mod:`.engine`): measured speed and actuators -> the engine model -> its sensors vs measured;
- ``vehicle`` (:mod:`.vehicle`): measured engine torque, clutch, gear, brake -> the vehicle model ->
  vehicle and engine speed vs measured.

The stand-alone modes build the run's models through the registry (``build_coupled_model``)
and read which signals each model needs and produces from its ``reads``/``writes``, so a
new ECU or engine model is validated the same way.
"""

from __future__ import annotations

from .common import ModeError, StandaloneOutput, run_standalone

MODES = ("coupled", "ecu", "engine", "vehicle")

__all__ = ["MODES", "ModeError", "StandaloneOutput", "run_standalone"]
