"""Designs of experiments: the points of a study in the unit cube and their factor values.

Pure functions of numbers; the study schema (``study.py``) calls them.

Designs
-------
``full_factorial``
    Every combination of every factor's levels (a range factor contributes ``n_levels``
    points spread over its range by its distribution).
``lhs``
    Latin hypercube of ``samples`` points (McKay, Beckman & Conover, *Technometrics* 21
    (1979) 239-245), ``scipy.stats.qmc.LatinHypercube``.
``sobol``
    Saltelli's cross-sampling scheme for first-order and total Sobol' indices (Saltelli,
    *Comput. Phys. Commun.* 145 (2002) 280-297; Saltelli et al., *Comput. Phys. Commun.*
    181 (2010) 259-270) on scrambled Sobol' points (``scipy.stats.qmc.Sobol``):
    ``N = samples`` base points of dimension 2·D give matrices A and B; each base point
    j contributes the rows ``A_j, AB^(1)_j, ..., AB^(D)_j, B_j`` (AB^(i) is A with column i
    taken from B), so the study has N·(D + 2) points. This is the row order
    ``SALib.analyze.sobol.analyze(..., calc_second_order=False)`` expects.
``list``
    Explicit points, each a mapping of factor path to value.

A unit coordinate ``u`` in [0, 1) maps to a factor value by the factor's distribution:
``levels`` pick level ``floor(u·n)``; ``uniform`` gives ``lo + u·(hi - lo)``;
``log_uniform`` gives ``exp(ln lo + u·(ln hi - ln lo))``.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence
from typing import Any

import numpy as np

__all__ = [
    "full_factorial_indices",
    "latin_hypercube",
    "saltelli_sobol",
    "range_levels",
    "value_from_unit",
]


def _qmc_engine(cls: type, d: int, seed: int) -> Any:
    """A ``scipy.stats.qmc`` engine seeded the way the installed scipy accepts."""
    rng = np.random.default_rng(seed)
    try:
        return cls(d, rng=rng)  # scipy >= 1.15
    except TypeError:  # pragma: no cover - older scipy
        return cls(d, seed=rng)


def latin_hypercube(n: int, d: int, seed: int) -> np.ndarray:
    """``n`` Latin-hypercube points in the unit cube [0, 1)^d (rows are points)."""
    from scipy.stats import qmc

    return _qmc_engine(qmc.LatinHypercube, d, seed).random(n)


def saltelli_sobol(n_base: int, d: int, seed: int) -> np.ndarray:
    """Saltelli cross-sampled Sobol' points: ``n_base·(d + 2)`` rows in [0, 1)^d.

    Parameters
    ----------
    n_base : int
        Base samples N, a power of 2 (the balance of Sobol' points needs it).
    d : int
        Number of factors D.
    seed : int
        Seed of the scrambling.

    Returns
    -------
    ndarray, shape (n_base·(d + 2), d)
        Rows ``A_j, AB^(1)_j … AB^(d)_j, B_j`` for j = 0 … N-1.

    Examples
    --------
    >>> saltelli_sobol(4, 2, seed=0).shape
    (16, 2)
    """
    from scipy.stats import qmc

    m = int(round(math.log2(n_base)))
    if 2**m != n_base:
        raise ValueError(f"n_base must be a power of 2 (got {n_base})")
    base = _qmc_engine(qmc.Sobol, 2 * d, seed).random_base2(m)
    a, b = base[:, :d], base[:, d:]
    rows = np.empty((n_base * (d + 2), d))
    step = d + 2
    rows[0::step] = a
    for i in range(d):
        ab = a.copy()
        ab[:, i] = b[:, i]
        rows[i + 1::step] = ab
    rows[step - 1::step] = b
    return rows


def full_factorial_indices(n_levels: Sequence[int]) -> list[tuple[int, ...]]:
    """Level indices of every combination, the last factor varying fastest.

    >>> full_factorial_indices([2, 3])[:4]
    [(0, 0), (0, 1), (0, 2), (1, 0)]
    """
    return list(itertools.product(*(range(n) for n in n_levels)))


def value_from_unit(u: float, *, levels: Sequence[Any] | None = None,
                    lo: float | None = None, hi: float | None = None,
                    distribution: str = "uniform") -> Any:
    """Factor value at unit coordinate ``u`` in [0, 1) (see the module docstring).

    >>> value_from_unit(0.5, levels=["a", "b", "c"])
    'b'
    >>> value_from_unit(0.25, lo=1.0, hi=2.0)
    1.25
    >>> round(value_from_unit(0.5, lo=1.0, hi=100.0, distribution="log_uniform"), 6)
    10.0
    """
    if levels is not None:
        return levels[min(int(math.floor(u * len(levels))), len(levels) - 1)]
    assert lo is not None and hi is not None
    if distribution == "log_uniform":
        return float(math.exp(math.log(lo) + u * (math.log(hi) - math.log(lo))))
    return float(lo + u * (hi - lo))


def range_levels(lo: float, hi: float, n: int, distribution: str = "uniform") -> list[float]:
    """``n`` levels from ``lo`` to ``hi`` inclusive, evenly spaced (log-spaced for log_uniform).

    >>> range_levels(1.0, 3.0, 3)
    [1.0, 2.0, 3.0]
    """
    if distribution == "log_uniform":
        return [float(x) for x in np.geomspace(lo, hi, n)]
    return [float(x) for x in np.linspace(lo, hi, n)]
