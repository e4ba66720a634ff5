"""Unit conversion at the measurement boundary (pint), with the spellings of our field.

Engine speed is written ``1/min`` in vcal (revolutions per minute). pint reads
``1/min`` as a bare frequency and ``rpm`` as revolution/minute (2π rad/min), so the
engine-speed spellings are normalised to ``revolution / minute`` first; ``rad/s``
then converts with the factor π/30 and ``1/min`` to ``rpm`` with 1. Dimensionless
spellings (``1``, ``-``, empty) become pint's dimensionless; ``%`` is percent.
"""

from __future__ import annotations

import functools

import numpy as np

#: measured unit spellings -> pint expression
_ALIASES = {
    "": "dimensionless", "1": "dimensionless", "-": "dimensionless", "—": "dimensionless",
    "[-]": "dimensionless", "none": "dimensionless",
    "1/min": "revolution/minute", "min^-1": "revolution/minute", "min-1": "revolution/minute",
    "u/min": "revolution/minute", "rpm": "revolution/minute", "r/min": "revolution/minute",
    "rev/min": "revolution/minute", "1/s": "revolution/second", "rps": "revolution/second",
    "%": "percent", "°c": "degC", "degc": "degC", "grad c": "degC", "°f": "degF", "nm": "N*m",
    "kg/h": "kg/hour", "g/h": "g/hour", "mg/s": "mg/s",
}


@functools.lru_cache(maxsize=1)
def _registry():
    import pint

    return pint.UnitRegistry(autoconvert_offset_to_baseunit=True)


def _parse(unit: str):
    key = unit.strip()
    expr = _ALIASES.get(key.lower(), key)
    ureg = _registry()
    try:
        return ureg.Unit(expr)
    except Exception as exc:  # pint raises several error types for unparsable units
        raise ValueError(f"unknown unit '{unit}' ({type(exc).__name__})") from None


def units_compatible(a: str, b: str) -> bool:
    """True when quantities in unit ``a`` convert to unit ``b``."""
    try:
        return _parse(a).dimensionality == _parse(b).dimensionality
    except ValueError:
        return False


def convert(values: np.ndarray, from_unit: str, to_unit: str) -> np.ndarray:
    """Values in ``from_unit`` expressed in ``to_unit`` (offsets such as °C handled).

    Raises ValueError naming both units when they do not convert.
    """
    src, dst = _parse(from_unit), _parse(to_unit)
    values = np.asarray(values, dtype=np.float64)
    if src == dst:
        return values.copy()
    if src.dimensionality != dst.dimensionality:
        raise ValueError(f"unit '{from_unit}' does not convert to '{to_unit}'"
                         f" ({src.dimensionality} vs {dst.dimensionality})")
    q = _registry().Quantity(values, src)
    return np.asarray(q.to(dst).magnitude, dtype=np.float64)


def same_unit(a: str, b: str) -> bool:
    """True when the two spellings denote the same unit (factor 1, no offset)."""
    try:
        ua, ub = _parse(a), _parse(b)
    except ValueError:
        return False
    if ua == ub:
        return True
    if ua.dimensionality != ub.dimensionality:
        return False
    probe = np.array([0.0, 1.0])
    return bool(np.allclose(convert(probe, a, b), probe, rtol=1e-12, atol=1e-12))
