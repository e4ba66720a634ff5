"""Emissions room: engine-out emission models (``none`` registered; the fast NO kinetics of
:mod:`.nox_kinetics` is a building block of the coming ``nox_co: kinetics`` model)."""

from .none import NoEmissions

__all__ = ["NoEmissions"]
