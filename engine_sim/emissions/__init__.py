"""Emissions room: engine-out emission models (``none`` so far)."""

from .none import NoEmissions

__all__ = ["NoEmissions"]
