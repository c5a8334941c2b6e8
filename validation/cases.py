"""The case catalogue: named categories of curves, each case rebuilt from its name and a seed.

A case is named ``"<category>/<index>"``; :func:`make_case` rebuilds the same
curve from that name and the battery's seed (``numpy.random.default_rng`` seeded
with ``(seed, crc32(category), index)``), so any failing case can be re-run
alone: ``make_case("periodic/3", seed=0)``.

Categories cover the knot structures (single Bezier span, uniform, non-uniform,
clamped, unclamped, repeated interior knots of every multiplicity, multiplicity
degree + 1, periodic with every seam multiplicity, nearly coincident knots),
rational curves, degrees 1 to 25, coordinates from 1e-6 to 1e6, and the
seed's families (Hermite, Bezier joins, cardinal, C2 interpolation with every
end condition).

Examples
--------
>>> from validation.cases import make_case
>>> case = make_case("clamped/0", seed=0)
>>> case.curve.is_clamped, case.category
(True, 'clamped')
>>> bool((make_case("clamped/0", seed=0).curve.control_points == case.curve.control_points).all())
True
"""

from __future__ import annotations

import zlib
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from splinecad import BSplineCurve
from splinecad import knots as _knots
from splinecad._scale import vector_norm

FloatArray = NDArray[np.float64]
Rng = np.random.Generator

#: Degrees of the "degree" category in case order (extremes first, all of 1..25 by case 24).
DEGREE_ORDER = (25, 1, 13, 2, 24, 3, 7, 19, 4, 5, 6, 8, 9, 10, 11, 12, 14, 15, 16, 17, 18,
                20, 21, 22, 23)

#: Exponents of the "scale" category's coordinate factor (1e-6 .. 1e6), in case order.
SCALE_ORDER = (-6, 6, 0, -3, 3, -5, 5, -4, 4, -2, 2, -1, 1)

#: The C2 interpolation end conditions of the seed (issue 3's names).
END_CONDITIONS = ("natural", "clamped", "chord", "parabolic", "not-a-knot", "periodic")


class CaseUnavailable(RuntimeError):
    """A case needs a splinecad module that is not available (yet)."""


@dataclass
class Case:
    """One curve of the battery with what the checks need to know about it."""

    category: str
    index: int
    seed: int
    curve: BSplineCurve
    description: str
    #: family data: points/parameters/tangents/end of an interpolation, join kind, ...
    data: dict[str, Any] = field(default_factory=dict)

    @property
    def name(self) -> str:
        return f"{self.category}/{self.index}"


def rng_for(category: str, index: int, seed: int) -> Rng:
    """The random generator of one case (independent of every other case)."""
    return np.random.default_rng([int(seed) & 0xFFFFFFFF, zlib.crc32(category.encode()),
                                  int(index)])


# -- helpers ----------------------------------------------------------------------------
def _points(rng: Rng, n: int, dim: int | None = None) -> FloatArray:
    d = int(rng.choice([2, 3, 3])) if dim is None else dim
    return rng.normal(size=(n, d))


def _domain(rng: Rng) -> tuple[float, float]:
    a = float(rng.uniform(-5, 5))
    return a, a + float(10 ** rng.uniform(-1, 1))


def _interior(rng: Rng, count: int, a: float, b: float, ratio: float = 50.0) -> FloatArray:
    """``count`` distinct sorted interior knots with spacings varying by up to ``ratio``."""
    if count <= 0:
        return np.empty(0)
    gaps = 10 ** rng.uniform(0, np.log10(ratio), size=count + 1)
    cum = np.cumsum(gaps)[:-1] / gaps.sum()
    return a + (b - a) * cum


def _clamped(rng: Rng, n: int, p: int, ratio: float = 50.0) -> FloatArray:
    a, b = _domain(rng)
    return np.concatenate([np.full(p + 1, a), _interior(rng, n - p - 1, a, b, ratio),
                           np.full(p + 1, b)])


def _weights(rng: Rng, n: int) -> FloatArray:
    return 10 ** rng.uniform(-1, 1, size=n)


def _maybe_weights(rng: Rng, n: int, prob: float = 0.3) -> FloatArray | None:
    return _weights(rng, n) if rng.random() < prob else None


def _kind(c: BSplineCurve) -> str:
    parts = [f"degree {c.degree}", f"{c.n_control} poles", f"{c.dim}D"]
    if c.is_rational:
        parts.append("rational")
    if c.is_periodic:
        parts.append("periodic")
    elif c.is_clamped:
        parts.append("clamped")
    else:
        parts.append("unclamped")
    return ", ".join(parts)


# -- knot-structure categories ----------------------------------------------------------
def _bezier(rng: Rng, index: int) -> tuple[BSplineCurve, str, dict[str, Any]]:
    p = 1 + index % 9
    a, b = (0.0, 1.0) if index % 2 == 0 else _domain(rng)
    k = np.concatenate([np.full(p + 1, a), np.full(p + 1, b)])
    c = BSplineCurve(_points(rng, p + 1), k, p, weights=_maybe_weights(rng, p + 1))
    return c, "single Bezier span", {}


def _uniform(rng: Rng, index: int) -> tuple[BSplineCurve, str, dict[str, Any]]:
    p = 1 + index % 5
    n = p + 1 + int(rng.integers(0, 8))
    c = BSplineCurve(_points(rng, n), _knots.uniform(n, p, _domain(rng)), p)
    return c, "uniform (unclamped) knots", {}


def _non_uniform(rng: Rng, index: int) -> tuple[BSplineCurve, str, dict[str, Any]]:
    p = 1 + index % 6
    n = p + 2 + int(rng.integers(0, 9))
    c = BSplineCurve(_points(rng, n), _clamped(rng, n, p, ratio=100.0), p,
                     weights=_maybe_weights(rng, n, 0.2))
    return c, "clamped non-uniform knots", {}


def _clamped_cat(rng: Rng, index: int) -> tuple[BSplineCurve, str, dict[str, Any]]:
    p = 1 + index % 6
    n = p + 1 + int(rng.integers(0, 9))
    c = BSplineCurve(_points(rng, n), _knots.clamped_uniform(n, p, _domain(rng)), p)
    return c, "clamped uniform knots", {}


def _unclamped(rng: Rng, index: int) -> tuple[BSplineCurve, str, dict[str, Any]]:
    p = 1 + index % 6
    n = p + 1 + int(rng.integers(1, 9))
    a, b = _domain(rng)
    k = np.sort(a + (b - a) * rng.random(n + p + 1))
    c = BSplineCurve(_points(rng, n), k, p, weights=_maybe_weights(rng, n, 0.2))
    return c, "unclamped non-uniform knots", {}


def _repeated(rng: Rng, index: int) -> tuple[BSplineCurve, str, dict[str, Any]]:
    """Interior knots of every multiplicity 1 .. degree in one curve."""
    p = 1 + index % 6
    mults = rng.permutation(np.arange(1, p + 1))
    a, b = _domain(rng)
    inner = _interior(rng, mults.size, a, b)
    flat = np.concatenate([np.full(p + 1, a), np.repeat(inner, mults), np.full(p + 1, b)])
    n = flat.size - p - 1
    c = BSplineCurve(_points(rng, n), flat, p, weights=_maybe_weights(rng, n, 0.25))
    return c, f"interior multiplicities {sorted(mults.tolist())}", {}


def _repeated_full(rng: Rng, index: int) -> tuple[BSplineCurve, str, dict[str, Any]]:
    """An interior knot of multiplicity degree + 1 (a break; splinecad only)."""
    p = 1 + index % 5
    a, b = _domain(rng)
    inner = _interior(rng, 3, a, b)
    mults = np.array([1, p + 1, max(1, p - 1)])
    rng.shuffle(mults)
    flat = np.concatenate([np.full(p + 1, a), np.repeat(inner, mults), np.full(p + 1, b)])
    n = flat.size - p - 1
    c = BSplineCurve(_points(rng, n), flat, p, weights=_maybe_weights(rng, n, 0.25))
    return c, f"interior multiplicities {mults.tolist()} (degree + 1: splinecad only)", {}


def _periodic(rng: Rng, index: int) -> tuple[BSplineCurve, str, dict[str, Any]]:
    """Closed curves with seam multiplicity 1 .. degree and random interior knots."""
    p = 1 + (index // 3) % 5
    m = 1 + index % p
    n_inner = int(rng.integers(max(0, p + 1 - m), p + 5))
    inner_mults = np.minimum(rng.choice([1, 1, 1, 2], size=n_inner), p)
    a, b = _domain(rng)
    inner = _interior(rng, n_inner, a, b)
    tau = np.concatenate([np.full(m, a), np.repeat(inner, inner_mults), np.full(m, b)])
    n = tau.size - m
    if n < p + 1:  # need degree + 1 distinct control points
        extra = _interior(rng, p + 1 - n, a, b)
        tau = np.sort(np.concatenate([tau, extra]))
        n = tau.size - m
    c = BSplineCurve.closed(_points(rng, n), p, knots=tau, weights=_maybe_weights(rng, n))
    return c, f"closed, seam multiplicity {m}", {"seam_multiplicity": m}


def _rational(rng: Rng, index: int) -> tuple[BSplineCurve, str, dict[str, Any]]:
    if index % 4 == 0:  # an exact circle: 9 poles, quadratic, weights 1 and sqrt(2)/2
        r = float(10 ** rng.uniform(-1, 1))
        s = np.sqrt(0.5)
        pts = r * np.array([[1, 0], [1, 1], [0, 1], [-1, 1], [-1, 0], [-1, -1], [0, -1],
                            [1, -1], [1, 0]], dtype=np.float64)
        w = np.array([1, s, 1, s, 1, s, 1, s, 1])
        k = np.array([0, 0, 0, 1, 1, 2, 2, 3, 3, 4, 4, 4], dtype=np.float64)
        return BSplineCurve(pts, k, 2, weights=w), "exact full circle (quadratic NURBS)", {}
    p = 1 + index % 6
    n = p + 1 + int(rng.integers(0, 8))
    c = BSplineCurve(_points(rng, n), _clamped(rng, n, p), p, weights=_weights(rng, n))
    return c, "random weights 0.1 .. 10", {}


def _degree(rng: Rng, index: int) -> tuple[BSplineCurve, str, dict[str, Any]]:
    p = DEGREE_ORDER[index % len(DEGREE_ORDER)]
    n = p + 1 + int(rng.integers(0, 6))
    kind = index // len(DEGREE_ORDER) % 2
    k = _clamped(rng, n, p) if kind == 0 else _knots.uniform(n, p, _domain(rng))
    c = BSplineCurve(_points(rng, n), k, p, weights=_maybe_weights(rng, n, 0.2))
    return c, f"degree {p}", {}


def _scale(rng: Rng, index: int) -> tuple[BSplineCurve, str, dict[str, Any]]:
    e = (SCALE_ORDER[index] if index < len(SCALE_ORDER) else float(rng.uniform(-6, 6)))
    s = 10.0 ** e
    p = 1 + index % 5
    n = p + 1 + int(rng.integers(0, 7))
    pts = s * (_points(rng, n) + rng.normal(size=(1, 1)))
    c = BSplineCurve(pts, _clamped(rng, n, p), p, weights=_maybe_weights(rng, n, 0.25))
    return c, f"coordinates ~1e{e:+.0f}" if float(e).is_integer() else f"coordinates ~{s:.1e}", {}


def _offset(rng: Rng, index: int) -> tuple[BSplineCurve, str, dict[str, Any]]:
    """A unit-size curve far from the origin (1e2 .. 1e6 away), as parts placed in an assembly.

    Derivatives do not depend on the position: figures relative to the size.
    """
    e = 2 + index % 5
    p = 1 + index % 5
    n = p + 1 + int(rng.integers(0, 7))
    direction = rng.normal(size=3)
    pts = _points(rng, n, 3) + 10.0 ** e * direction / vector_norm(direction)
    c = BSplineCurve(pts, _clamped(rng, n, p), p, weights=_maybe_weights(rng, n, 0.25))
    return c, f"unit size, 1e{e} from the origin", {}


def _close_knots(rng: Rng, index: int) -> tuple[BSplineCurve, str, dict[str, Any]]:
    """A cluster of nearly coincident knots (gaps 1e-6 .. 1e-12 of the domain)."""
    p = 2 + index % 4
    a, b = _domain(rng)
    base = _interior(rng, 3, a, b)
    gap = (b - a) * 10 ** -(6 + (index % 7))
    cluster = base[1] + gap * np.arange(1, 1 + int(rng.integers(1, 4)))
    inner = np.sort(np.concatenate([base, cluster]))
    flat = np.concatenate([np.full(p + 1, a), inner, np.full(p + 1, b)])
    n = flat.size - p - 1
    c = BSplineCurve(_points(rng, n), flat, p, weights=_maybe_weights(rng, n, 0.2))
    return c, f"knots {gap / (b - a):.0e} x domain apart", {}


def _refined(rng: Rng, index: int) -> tuple[BSplineCurve, str, dict[str, Any]]:
    """A smooth curve refined with many knots of multiplicity degree - 1 (as CAD files hold).

    The geometry stays that of a smooth two-span curve while the control
    polygon gets dense, so derivatives evaluated from the refined poles cancel
    heavily: the situation of the corpus's C1 surfaces-of-revolution edges.
    """
    p = 3 + index % 6
    a, b = _domain(rng)
    base = BSplineCurve(_points(rng, p + 2, 3) * 3.0, np.concatenate(
        [np.full(p + 1, a), [a + (b - a) * rng.uniform(0.3, 0.7)], np.full(p + 1, b)]), p)
    extra = _interior(rng, 8 + index % 16, a, b, ratio=10.0)  # well separated, as CAD has
    c = base.refine(np.repeat(extra, p - 1))
    return c, f"smooth curve refined with {extra.size} knots of multiplicity {p - 1}", {}


# -- the seed's families ----------------------------------------------------------------
def _need(module: str) -> Any:
    import importlib

    try:
        return importlib.import_module(f"splinecad.{module}")
    except ImportError as exc:
        raise CaseUnavailable(f"not available yet: splinecad.{module} ({exc})") from None


def _walk(rng: Rng, n: int, dim: int) -> FloatArray:
    """Points along a random walk with chords of comparable length (no zero chords)."""
    steps = rng.normal(size=(n - 1, dim))
    steps /= vector_norm(steps, axis=1, keepdims=True)
    steps *= rng.uniform(0.3, 1.5, size=(n - 1, 1))
    return np.concatenate([np.zeros((1, dim)), np.cumsum(steps, axis=0)]) + rng.normal(size=dim)


def _hermite(rng: Rng, index: int) -> tuple[BSplineCurve, str, dict[str, Any]]:
    mod = _need("hermite")
    k = 2 + index % 6
    dim = 2 + index % 2
    pts = _walk(rng, k, dim)
    tans = rng.normal(size=(k, dim))
    a, b = _domain(rng)
    params = np.concatenate([[a], _interior(rng, k - 2, a, b, 10.0), [b]])
    c = mod.hermite_spline(pts, tans, params)
    return c, f"Hermite spline, {k} points", {"points": pts, "tangents": tans,
                                              "parameters": params}


JOIN_KINDS = ("G0", "G1", "C1")


def _bezier_join(rng: Rng, index: int) -> tuple[BSplineCurve, str, dict[str, Any]]:
    mod = _need("bezier")
    kind = JOIN_KINDS[index % 3]
    p = 2 + (index // 3) % 4
    dim = 2 + index % 2
    pa = rng.normal(size=(p + 1, dim))
    pb = rng.normal(size=(p + 1, dim))
    pb[0] = pa[-1]
    leg = pa[-1] - pa[-2]
    ratio = 1.0
    if kind == "G1":
        ratio = float(rng.choice([0.25, 0.5, 2.0, 3.0]))
        pb[1] = pb[0] + ratio * leg
    elif kind == "C1":
        pb[1] = pb[0] + leg
    else:  # make sure the G0 join has a real corner
        side = rng.normal(size=dim)
        side -= side @ leg / (leg @ leg) * leg
        pb[1] = pb[0] + side
    a = mod.BezierCurve(pa).to_bspline()
    b = mod.BezierCurve(pb).to_bspline()
    # the joined curve on [0, 2]: a knot of multiplicity p at 1 (the join)
    flat = np.concatenate([np.zeros(p + 1), np.ones(p), np.full(p + 1, 2.0)])
    c = BSplineCurve(np.vstack([pa, pb[1:]]), flat, p)
    return c, f"{kind} join of two degree-{p} Bezier curves", {
        "join": kind, "ratio": ratio, "a": a, "b": b, "pa": pa, "pb": pb}


def _cardinal(rng: Rng, index: int) -> tuple[BSplineCurve, str, dict[str, Any]]:
    mod = _need("cardinal")
    k = 3 + index % 6
    dim = 2 + index % 2
    pts = _walk(rng, k, dim)
    tension = float((0.0, 0.5, -0.5, 0.9)[index % 4])
    c = mod.cardinal_spline(pts, tension, parameters="uniform")
    label = "Catmull-Rom" if tension == 0 else f"tension {tension:g}"
    return c, f"cardinal spline ({label}), {k} points", {"points": pts, "tension": tension}


def _c2(end: str) -> Callable[[Rng, int], tuple[BSplineCurve, str, dict[str, Any]]]:
    def build(rng: Rng, index: int) -> tuple[BSplineCurve, str, dict[str, Any]]:
        mod = _need("interpolate")
        k = 4 + index % 8
        dim = 2 + index % 2
        pts = _walk(rng, k, dim)
        kw: dict[str, Any] = {"end": end}
        style = ("chord", "explicit", "uniform", "centripetal")[index % 4]
        params: Any = style
        if style == "explicit":
            a, b = _domain(rng)
            count = k + 1 if end == "periodic" else k
            params = np.concatenate([[a], _interior(rng, count - 2, a, b, 5.0), [b]])
        kw["parameters"] = params
        tangents = None
        if end == "clamped":
            tangents = (rng.normal(size=dim), rng.normal(size=dim))
            kw["tangents"] = tangents
        c = mod.interpolate_cubic(pts, **kw)
        return c, f"C2 cubic, end {end!r}, {style} parameters, {k} points", {
            "points": pts, "end": end, "parameters": params, "tangents": tangents}
    return build


Builder = Callable[[Rng, int], tuple[BSplineCurve, str, dict[str, Any]]]

#: Category name -> builder(rng, index) -> (curve, description, data).
CATEGORIES: dict[str, Builder] = {
    "bezier": _bezier,
    "uniform": _uniform,
    "non-uniform": _non_uniform,
    "clamped": _clamped_cat,
    "unclamped": _unclamped,
    "repeated": _repeated,
    "repeated-p+1": _repeated_full,
    "periodic": _periodic,
    "rational": _rational,
    "degree": _degree,
    "scale": _scale,
    "offset": _offset,
    "close-knots": _close_knots,
    "refined": _refined,
    "hermite": _hermite,
    "bezier-join": _bezier_join,
    "cardinal": _cardinal,
    **{f"c2-{end}": _c2(end) for end in END_CONDITIONS},
}


def parse_categories(values: list[str] | None) -> list[str]:
    """Category names from repeatable / comma-separated options (all when empty).

    A prefix ending in ``*`` selects several (``c2-*``).

    Raises
    ------
    ValueError
        For an unknown category, listing the known ones.
    """
    if not values:
        return list(CATEGORIES)
    names: list[str] = []
    for v in values:
        for part in v.split(","):
            part = part.strip()
            if not part:
                continue
            if part.endswith("*"):
                hits = [c for c in CATEGORIES if c.startswith(part[:-1])]
            else:
                hits = [part] if part in CATEGORIES else []
            if not hits:
                raise ValueError(f"unknown category {part!r}; known: {', '.join(CATEGORIES)}")
            names.extend(h for h in hits if h not in names)
    return names


def case_names(categories: list[str], cases_per_category: int) -> list[str]:
    """The case names of a battery, category by category."""
    return [f"{c}/{i}" for c in categories for i in range(cases_per_category)]


def make_case(name: str, seed: int = 0) -> Case:
    """Rebuild a case from its name ``"<category>/<index>"`` and the battery's seed.

    Raises
    ------
    CaseUnavailable
        When the case's family module is not available.
    ValueError
        For an unknown category or a malformed name.
    """
    category, _, idx = name.rpartition("/")
    if category not in CATEGORIES or not idx.isdigit():
        raise ValueError(f"case name must be '<category>/<index>' with a known category,"
                         f" got {name!r}")
    index = int(idx)
    curve, desc, data = CATEGORIES[category](rng_for(category, index, seed), index)
    return Case(category, index, int(seed), curve, f"{desc}; {_kind(curve)}", data)
