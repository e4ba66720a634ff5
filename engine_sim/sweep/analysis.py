"""Analysis of a study table: main effects, sensitivity indices, Pareto fronts.

Pure functions of arrays (and of a :class:`~engine_sim.sweep.table.StudyTable`).
Points without a result (status ``error``, or a NaN response) are left out.

Main effect of factor i on response Y
    The mean of Y over the points at each level of factor i (for a factor drawn from a
    continuous range, over quantile bins of its values): :math:`\\bar Y(x_i)`.
Main-effect variance share (full factorial and list designs)
    :math:`\\eta_i^2 = \\mathrm{Var}_{x_i}(E[Y \\mid x_i]) / \\mathrm{Var}(Y)`, the
    first-order share of variance of a balanced design (ANOVA main effect; equal to the
    first-order Sobol' index of the discrete design).
Sobol' indices (``sobol`` design)
    First-order S1 and total ST with bootstrap confidence intervals, by
    ``SALib.analyze.sobol.analyze`` (Saltelli et al., *Comput. Phys. Commun.* 181 (2010)
    259-270, eq. (b) for S1; Jansen, *Comput. Phys. Commun.* 117 (1999) 35-43 for ST)
    on the Saltelli rows of the design (see ``design.saltelli_sobol``).
Standardised regression coefficients (``lhs`` design)
    :math:`\\mathrm{SRC}_i = \\beta_i\\, \\sigma_{u_i} / \\sigma_Y` of the least-squares fit
    :math:`Y \\approx \\beta_0 + \\sum_i \\beta_i u_i` on the design coordinates u. For
    a model close to linear (:math:`R^2` near 1), :math:`\\mathrm{SRC}_i^2` is the share of
    variance explained by factor i (Saltelli et al., *Global Sensitivity Analysis: The
    Primer*, Wiley 2008, sec. 1.2.5). :math:`R^2` is reported alongside: below about 0.7
    the coefficients describe the linear part only.
Pareto front of two responses, both minimised
    The points no other point beats in both (weakly, and strictly in one).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

__all__ = ["MainEffect", "main_effects", "variance_shares", "sobol_indices", "src_indices", "pareto_front"]

#: most bins of a continuous factor's main effect
MAX_BINS = 5


@dataclass
class MainEffect:
    """Mean response at each level (or bin) of one factor."""

    factor: str
    labels: list[str]
    x: np.ndarray | None  # numeric level or bin mean, None for non-numeric levels
    mean: np.ndarray
    count: np.ndarray


def _groups(values: np.ndarray, info: dict[str, Any], continuous: bool) -> list[tuple[str, float | None, np.ndarray]]:
    """(label, x, mask) of each level or bin of a factor's values."""
    n = values.size
    if continuous and values.dtype != object:
        k = int(min(MAX_BINS, max(2, n // 4)))
        edges = np.quantile(values, np.linspace(0.0, 1.0, k + 1))
        idx = np.clip(np.searchsorted(edges, values, side="right") - 1, 0, k - 1)
        out = []
        for b in range(k):
            m = idx == b
            if m.any():
                out.append((f"{edges[b]:.4g}-{edges[b + 1]:.4g}", float(values[m].mean()), m))
        return out
    if values.dtype == object:
        order = list(dict.fromkeys(values.tolist()))
        return [(str(v), None, values == v) for v in order]
    return [(f"{v:.6g}", float(v), values == v) for v in np.unique(values)]


def _continuous(table, path: str) -> bool:
    return table.factor_info[path]["kind"] == "range" and table.design in ("lhs", "sobol")


def main_effects(table, response: str) -> list[MainEffect]:
    """Main effect of every factor on ``response`` (mean response per level or bin)."""
    y = table.responses[response]
    ok = np.isfinite(y)
    out = []
    for path, values in table.factors.items():
        groups = _groups(values[ok], table.factor_info[path], _continuous(table, path))
        yy = y[ok]
        labels = [g[0] for g in groups]
        xs = [g[1] for g in groups]
        out.append(MainEffect(path, labels, None if any(x is None for x in xs) else np.asarray(xs, float),
                              np.asarray([yy[m].mean() for _l, _x, m in groups]),
                              np.asarray([int(m.sum()) for _l, _x, m in groups])))
    return out


def variance_shares(table, response: str) -> dict[str, float]:
    """Main-effect variance share of each factor (see the module docstring).

    >>> from types import SimpleNamespace as NS
    >>> t = NS(design="full_factorial", responses={"y": np.array([0., 1., 2., 3.])},
    ...        factors={"a": np.array([0., 0., 1., 1.]), "b": np.array([0., 1., 0., 1.])},
    ...        factor_info={"a": {"kind": "levels"}, "b": {"kind": "levels"}})
    >>> {k: round(v, 3) for k, v in variance_shares(t, "y").items()}
    {'a': 0.8, 'b': 0.2}
    """
    y = table.responses[response]
    ok = np.isfinite(y)
    yy = y[ok]
    var = float(yy.var())
    shares = {}
    for path, values in table.factors.items():
        groups = _groups(values[ok], table.factor_info[path], _continuous(table, path))
        cond = np.concatenate([np.full(int(m.sum()), yy[m].mean()) for _l, _x, m in groups]) if groups else np.zeros(0)
        shares[path] = float(cond.var() / var) if var > 0.0 and cond.size else 0.0
    return shares


def sobol_indices(table, response: str, seed: int = 0) -> dict[str, dict[str, float]]:
    """First-order and total Sobol' indices (SALib) of ``response`` for a ``sobol`` design.

    Base samples with a missing response anywhere in their D + 2 rows are dropped.
    Returns factor -> {S1, S1_conf, ST, ST_conf}.
    """
    from SALib.analyze import sobol

    names = list(table.factors)
    d = len(names)
    y = table.responses[response]
    step = d + 2
    blocks = y.reshape(-1, step)
    blocks = blocks[np.all(np.isfinite(blocks), axis=1)]
    if blocks.shape[0] < 2 or float(np.var(blocks)) == 0.0:
        return {p: {"S1": float("nan"), "S1_conf": float("nan"), "ST": float("nan"), "ST_conf": float("nan")} for p in names}
    problem = {"num_vars": d, "names": names, "bounds": [[0.0, 1.0]] * d}
    si = sobol.analyze(problem, blocks.reshape(-1), calc_second_order=False, print_to_console=False, seed=seed)
    return {p: {k: float(si[k][i]) for k in ("S1", "S1_conf", "ST", "ST_conf")} for i, p in enumerate(names)}


def src_indices(unit: np.ndarray, y: np.ndarray, names: list[str]) -> tuple[dict[str, float], float]:
    """Standardised regression coefficients and R^2 of ``y`` on the unit coordinates.

    >>> u = np.array([[0.1, 0.9], [0.4, 0.2], [0.6, 0.7], [0.9, 0.4]])
    >>> src, r2 = src_indices(u, 2.0 * u[:, 0], ["a", "b"])
    >>> round(src["a"], 6), round(abs(src["b"]), 6), round(r2, 6)
    (1.0, 0.0, 1.0)
    """
    ok = np.isfinite(y)
    x, yy = unit[ok], y[ok]
    sy = yy.std()
    if yy.size <= x.shape[1] + 1 or sy == 0.0:
        return {p: float("nan") for p in names}, float("nan")
    a = np.column_stack([np.ones(yy.size), x])
    beta, *_ = np.linalg.lstsq(a, yy, rcond=None)
    resid = yy - a @ beta
    r2 = 1.0 - float(resid @ resid) / float(((yy - yy.mean()) ** 2).sum())
    return {p: float(beta[i + 1] * x[:, i].std() / sy) for i, p in enumerate(names)}, r2


def pareto_front(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Indices of the non-dominated points of (a, b), both minimised, sorted by a.

    >>> pareto_front(np.array([1., 2., 3., 2.5]), np.array([3., 1., 0.5, 2.]))
    array([0, 1, 2])
    """
    ok = np.flatnonzero(np.isfinite(a) & np.isfinite(b))
    order = ok[np.lexsort((b[ok], a[ok]))]
    front, best_b = [], np.inf
    for i in order:
        if b[i] < best_b:
            front.append(int(i))
            best_b = b[i]
    return np.asarray(front, dtype=np.int64)
