"""Aftertreatment room: exhaust aftertreatment models (``none`` so far)."""

from .none import NoCatalyst

__all__ = ["NoCatalyst"]
