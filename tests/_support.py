"""Helpers shared by the core test modules (scales for tolerances, sample parameters)."""

from __future__ import annotations

import numpy as np

from splinecad import BSplineCurve


def scale(curve: BSplineCurve) -> float:
    """The size a point error is measured against: the polygon's size or its distance."""
    return max(curve.size, float(np.abs(curve.control_points).max()), 1e-300)


def hodograph_scales(ctrl: np.ndarray, k: np.ndarray, p: int, nmax: int) -> list[float]:
    """max |P^(j)| of the j-th hodograph's control points, j = 0..nmax (0/0 -> 0)."""
    out = [float(np.abs(ctrl).max())]
    c, t, q = np.asarray(ctrl, dtype=float), np.asarray(k, dtype=float), p
    for _ in range(nmax):
        if q == 0:
            out.append(0.0)
            continue
        dt = t[q + 1: q + c.shape[0]] - t[1: c.shape[0]]
        with np.errstate(divide="ignore", invalid="ignore"):
            c = np.where(dt[:, None] > 0, q * np.diff(c, axis=0) / dt[:, None], 0.0)
        t, q = t[1:-1], q - 1
        out.append(float(np.abs(c).max()) if c.size else 0.0)
    return out


def knots_and_random(curve: BSplineCurve, count: int, seed: int) -> np.ndarray:
    """Every distinct knot in the domain, then ``count`` seeded random parameters."""
    a, b = curve.domain
    k = curve.knots
    at = np.unique(k[(k >= a) & (k <= b)])
    return np.concatenate([at, np.random.default_rng(seed).uniform(a, b, count)])
