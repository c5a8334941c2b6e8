"""Random building blocks: extreme-but-valid magnitudes, knot vectors, curves.

Everything here is plain numpy driven by one ``numpy.random.Generator``, so a
case is a pure function of ``(seed, index)``.  Valid inputs cover the whole
float range: coordinates 1e-323..1e308 (and far from the origin), weights
1e-300..1e300, degrees 1..30, knot spans down to the smallest normal float,
ulp-close knots, every multiplicity, clamped, unclamped and closed knots.
"""

from __future__ import annotations

from typing import Any

import numpy as np

Rng = np.random.Generator
TINY = float(np.finfo(np.float64).tiny)


def degree(rng: Rng, high: int = 30) -> int:
    """Mostly low degrees (the Horner path), some to 10, a few up to ``high``."""
    r = rng.random()
    if r < 0.6 or high <= 5:
        return int(rng.integers(1, min(high, 5) + 1))
    if r < 0.9 or high <= 10:
        return int(rng.integers(6, min(high, 10) + 1))
    return int(rng.integers(11, high + 1))


def magnitude(rng: Rng) -> float:
    """A coordinate scale: 1, moderate, or anywhere in the float range."""
    r = rng.random()
    if r < 0.45:
        return 1.0
    if r < 0.7:
        return float(10.0 ** rng.uniform(-6, 6))
    return float(10.0 ** rng.uniform(-320, 307.5))


def points(rng: Rng, n: int, dim: int) -> np.ndarray:
    """(n, dim) control points: random at a scale, sometimes offset, collinear or coincident."""
    s = magnitude(rng)
    kind = rng.random()
    if kind < 0.08:  # all coincident
        return np.repeat(rng.uniform(-1, 1, (1, dim)) * s, n, axis=0)
    if kind < 0.16:  # collinear, equally spaced
        d = rng.uniform(-1, 1, dim)
        return np.outer(np.linspace(-1, 1, n), d) * s
    pts = rng.uniform(-1, 1, (n, dim)) * s
    if rng.random() < 0.2 and s < 1e290:  # far from the origin
        pts = pts + rng.uniform(-1, 1, dim) * s * float(10.0 ** rng.uniform(1, 12))
    if rng.random() < 0.1:  # integers / exact zeros
        pts = np.round(pts / s * 4) * s
    return np.asarray(pts, dtype=np.float64)


def weights(rng: Rng, n: int) -> np.ndarray:
    """Positive weights: moderate, all equal, or spread over up to 1e-300..1e300."""
    r = rng.random()
    if r < 0.5:
        return rng.uniform(0.2, 5.0, n)
    if r < 0.65:
        return np.full(n, float(10.0 ** rng.uniform(-300, 300)))
    lo = rng.uniform(-300, 0)
    hi = rng.uniform(0, 300)
    span = min(hi - lo, float(rng.choice([6.0, 30.0, 600.0])))
    e = rng.uniform(0, span, n) + lo
    return np.asarray(10.0 ** e, dtype=np.float64)


def _domain(rng: Rng) -> tuple[float, float]:
    r = rng.random()
    if r < 0.5:
        return 0.0, 1.0
    if r < 0.8:
        a = float(rng.uniform(-10, 10))
        return a, a + float(10.0 ** rng.uniform(-3, 3))
    s = float(10.0 ** rng.uniform(-300, 300))
    a = float(rng.uniform(-2, 2)) * s * (10.0 ** rng.uniform(0, 8) if s < 1e290 else 1.0)
    b = a + s
    if not (np.isfinite(b) and b > a and (b - a) > TINY * 64):
        return 0.0, 1.0
    return a, b


def _breaks(rng: Rng, count: int, a: float, b: float) -> np.ndarray:
    """``count`` distinct interior values in (a, b), sorted, at least TINY apart."""
    r = rng.random()
    if r < 0.4:
        t = np.linspace(a, b, count + 2)[1:-1]
    elif r < 0.75:
        t = np.sort(rng.uniform(a, b, count))
    elif r < 0.9:  # graded: spans of very different lengths
        g = np.cumsum(10.0 ** rng.uniform(-8, 0, count + 1))
        t = a + (b - a) * g[:-1] / g[-1]
    else:  # ulp-close neighbours
        t = np.sort(rng.uniform(a, b, count))
        for i in range(1, count, 2):
            t[i] = np.nextafter(t[i - 1], np.inf) if rng.random() < 0.5 else t[i - 1] + (
                b - a) * 1e-12
    t = np.asarray(t, dtype=np.float64)
    out = []
    last = a
    for x in t:
        x = float(min(max(x, last), b))
        if x - last < TINY or b - x < TINY:
            continue
        out.append(x)
        last = x
    return np.asarray(out, dtype=np.float64)


def open_knots(rng: Rng, p: int, n_hint: int) -> tuple[np.ndarray, str]:
    """A valid flat knot vector (clamped, unclamped, repeated interior knots) and its kind."""
    a, b = _domain(rng)
    kind = str(rng.choice(["clamped", "clamped", "unclamped", "repeated", "bezier", "subnormal"]))
    if kind == "subnormal":
        # spans a few times the smallest normal float: valid, and as short as allowed
        a = 0.0 if rng.random() < 0.5 else -float(rng.integers(1, 5)) * TINY
        h = TINY * float(rng.integers(1, 8))
        count = max(n_hint - p - 1, 0)
        inner = a + h * np.arange(1, count + 1)
        b = a + h * (count + 1)
        return np.concatenate([np.full(p + 1, a), inner, np.full(p + 1, b)]), kind
    if kind == "bezier":
        return np.concatenate([np.full(p + 1, a), np.full(p + 1, b)]), kind
    count = max(n_hint - p - 1, 0)
    inner = _breaks(rng, count, a, b)
    if kind == "repeated" and inner.size:
        mults = rng.integers(1, p + 2, inner.size)
        inner = np.repeat(inner, mults)[: max(count, 1) + p]
    k = np.concatenate([np.full(p + 1, a), inner, np.full(p + 1, b)])
    if kind == "unclamped":
        h = (b - a) / max(inner.size + 1, 1)
        if rng.random() < 0.3:
            h = h * 10.0 ** rng.uniform(-5, 5)
        lo = a - h * np.arange(p, 0, -1)
        hi = b + h * np.arange(1, p + 1)
        k = np.concatenate([lo, [a], inner, [b], hi])
        if not np.all(np.isfinite(k)) or np.any((np.diff(k) > 0) & (np.diff(k) < TINY)) \
                or np.any(np.diff(k) < 0):
            k = np.concatenate([np.full(p + 1, a), inner, np.full(p + 1, b)])
            kind = "clamped"
    return np.asarray(k, dtype=np.float64), kind


def closed_knots(rng: Rng, p: int, n: int) -> np.ndarray | None:
    """One period of knots for a closed curve of n points (None: the default uniform)."""
    if rng.random() < 0.3:
        return None
    m = int(rng.integers(1, p + 1)) if rng.random() < 0.3 else 1
    a, b = _domain(rng)
    inner = _breaks(rng, n - m, a, b)
    if inner.size != n - m:
        return None
    return np.concatenate([np.full(m, a), inner, np.full(m, b)])


def curve_values(rng: Rng, *, rational: bool | None = None, closed: bool | None = None,
                 max_degree: int = 30, dims: tuple[int, int] = (1, 4)
                 ) -> tuple[dict[str, Any], str, dict[str, Any]]:
    """Values and the statement that builds a valid curve ``c``, plus facts about it."""
    p = degree(rng, max_degree)
    dim = int(rng.integers(dims[0], dims[1] + 1))
    if closed is None:
        closed = rng.random() < 0.2
    if rational is None:
        rational = rng.random() < 0.35
    extra = int(rng.integers(0, 8)) if rng.random() < 0.9 else int(rng.integers(8, 40))
    vals: dict[str, Any] = {}
    if closed:
        n = p + 1 + extra
        tau = closed_knots(rng, p, n)
        vals["P"] = points(rng, n, dim)
        if rational:
            vals["W"] = weights(rng, n)
        args = f"P, {p}"
        if tau is not None:
            vals["K"] = tau
            args += ", knots=K"
        if rational:
            args += ", weights=W"
        stmt = f"c = BSplineCurve.closed({args})"
        info = {"degree": p, "closed": True, "kind": "closed", "rational": rational}
        return vals, stmt, info
    k, kind = open_knots(rng, p, p + 1 + extra)
    n = k.size - p - 1
    vals["P"] = points(rng, n, dim)
    vals["K"] = k
    if rational:
        vals["W"] = weights(rng, n)
    stmt = f"c = BSplineCurve(P, K, {p}" + (", weights=W)" if rational else ")")
    info = {"degree": p, "closed": False, "kind": kind, "rational": rational}
    return vals, stmt, info


def parameters_in(rng: Rng, knots: np.ndarray, p: int, n: int, count: int,
                  closed: bool) -> np.ndarray:
    """Parameters in the domain: random, at knots, at the ends, ulp next to knots."""
    a, b = float(knots[p]), float(knots[n])
    inner = knots[p: n + 1]
    out = []
    for _ in range(count):
        r = rng.random()
        if r < 0.4:
            x = float(rng.uniform(a, b))
        elif r < 0.7:
            x = float(rng.choice(inner))
        elif r < 0.8:
            x = a if rng.random() < 0.5 else b
        else:
            x = float(np.nextafter(float(rng.choice(inner)), np.inf if rng.random() < 0.5
                                   else -np.inf))
        x = min(max(x, a), b)
        if closed and x >= b:
            x = a
        out.append(x)
    return np.asarray(out, dtype=np.float64)
