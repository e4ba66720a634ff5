"""Engine room: engine models behind the actuator/sensor buses."""

from .map_engine import FuelParams, MapEngine, MapEngineParams

__all__ = ["FuelParams", "MapEngine", "MapEngineParams"]
