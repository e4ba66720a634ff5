"""ECU room: engine control functions on the 10 ms task."""

from .basic import BasicEcu, BasicEcuParams

__all__ = ["BasicEcu", "BasicEcuParams"]
