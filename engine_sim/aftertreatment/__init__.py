"""Aftertreatment room: exhaust aftertreatment models.

``none`` (tailpipe = engine-out) and ``twc`` (three-way catalyst, thesis 3.7): monolith
(``monolith.py``), washcoat (``washcoat.py``), kinetics (``kinetics.py``), transport
(``transport.py``), species and reactions (``chemistry.py``), bench feed (``feed.py``),
light-off bench (``lightoff.py``) and parameter fitting (``fit.py``).
"""

from .none import NoCatalyst

__all__ = ["NoCatalyst"]
