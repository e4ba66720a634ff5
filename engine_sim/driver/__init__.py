"""Driver room: pedals, clutch and gear lever from the cycle's target speed."""

from .pi import PiDriver, PiDriverParams

__all__ = ["PiDriver", "PiDriverParams"]
