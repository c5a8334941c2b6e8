"""Hypothesis strategies for knot vectors, curves and parameters.

The project's own property tests draw their inputs from here, and users can do
the same in theirs.  Every strategy keeps its values well-conditioned, so that
a property can be checked to ~1e-12 relative to the curve's size:

* coordinates lie in ``[-bound, bound]`` (default 10), weights in ``[0.2, 5]``;
* knot spacings within one vector differ by a factor of at most 4, except in
  the dedicated ``"nearly_coincident"`` kind, where pairs of knots sit
  ``1e-9`` (relative to the domain's length) apart;
* domains start in ``[-2, 2]`` and are ``0.5`` to ``4`` long.

Parameters (``degree``, ``dim``, ``n``, ``multiplicity``, ``kind``,
``rational``, ``periodic``) may be given either as fixed values or as
strategies drawing them, e.g. ``curves(kind=st.sampled_from(["clamped",
"repeated"]), degree=st.integers(2, 4))``.

``curves(occ_compatible=True)`` (and ``closed_curves``/``knot_vectors`` with
the same option) draws only curves OpenCASCADE's ``Geom_BSplineCurve``
accepts: dimension 2 or 3, degree <= 25, interior multiplicities <= degree.
The default draws every curve splinecad supports (dimension 1, interior
knots of multiplicity ``degree + 1``), which OCCT partly refuses.

This is the only splinecad module that imports Hypothesis.

Examples
--------
>>> from hypothesis import given, settings
>>> from splinecad import strategies as sst
>>> @given(sst.curves(degree=3, dim=2))
... @settings(max_examples=10, deadline=None)
... def test_ends(curve):
...     a, b = curve.domain
...     assert curve(a).shape == (2,)
>>> test_ends()
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, Literal, TypeVar, cast

import numpy as np
from hypothesis import reject
from hypothesis import strategies as st
from hypothesis.errors import InvalidArgument
from numpy.typing import NDArray

from .bspline import BSplineCurve

__all__ = [
    "KNOT_KINDS",
    "degrees",
    "knot_vectors",
    "uniform_knots",
    "clamped_uniform_knots",
    "clamped_knots",
    "unclamped_knots",
    "repeated_knots",
    "nearly_coincident_knots",
    "control_points",
    "weights",
    "curves",
    "closed_curves",
    "parameters",
    "curves_and_parameters",
]

FloatArray = NDArray[np.float64]
T = TypeVar("T")
IntLike = int | st.SearchStrategy[int]
Kind = Literal["uniform", "clamped_uniform", "clamped", "unclamped", "repeated",
               "nearly_coincident", "any"]

#: The knot-vector kinds :func:`knot_vectors` knows (besides ``"any"``).
KNOT_KINDS: tuple[str, ...] = ("uniform", "clamped_uniform", "clamped", "unclamped",
                               "repeated", "nearly_coincident")

#: Distance of nearly coincident knots, relative to the domain's length.
NEAR = 1e-9

_SPACING = st.floats(1.0, 4.0, allow_nan=False, allow_infinity=False)
_DEGREES = st.integers(1, 5)
_DIMS = st.integers(1, 3)
_BOOLS = st.booleans()


def _strategy(value: Any, name: str) -> st.SearchStrategy[Any]:
    """A strategy from a fixed value or a strategy."""
    if isinstance(value, st.SearchStrategy):
        return value
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise InvalidArgument(f"{name} must be an int or a strategy of ints, got {value!r}")
    return st.just(int(value))


def _draw_int(draw: Callable[[st.SearchStrategy[T]], T], value: Any, name: str) -> int:
    x = draw(_strategy(value, name))
    if isinstance(x, bool) or not isinstance(x, (int, np.integer)):
        raise InvalidArgument(f"{name} must draw ints, drew {x!r}")
    return int(x)


#: OpenCASCADE's Geom_BSplineCurve::MaxDegree().
OCC_MAX_DEGREE = 25


def _draw_kind(draw: Callable[[st.SearchStrategy[Any]], Any], kind: Any) -> str:
    """The knot kind: a fixed name or one drawn from a strategy; ``"any"`` stays."""
    k = draw(kind) if isinstance(kind, st.SearchStrategy) else kind
    if not isinstance(k, str) or k not in KNOT_KINDS + ("any",):
        raise InvalidArgument(f"kind must be one of {KNOT_KINDS + ('any',)} (or a strategy"
                              f" drawing them), got {k!r}")
    return k


def _occ_degree(draw: Callable[[st.SearchStrategy[Any]], Any], degree: Any) -> int:
    """A degree OCCT accepts: a fixed one above 25 is an error, a drawn one is discarded."""
    p = _draw_int(draw, degree, "degree")
    if p > OCC_MAX_DEGREE:
        if isinstance(degree, st.SearchStrategy):
            reject()
        raise InvalidArgument(f"occ_compatible=True needs degree <= {OCC_MAX_DEGREE}"
                              f" (OpenCASCADE's MaxDegree), got {p}")
    return p


def _occ_dim(draw: Callable[[st.SearchStrategy[Any]], Any], dim: Any) -> int:
    """A dimension OCCT accepts (2 or 3); the default strategy draws 2..3."""
    if dim is _DIMS:
        return int(draw(st.integers(2, 3)))
    d = _draw_int(draw, dim, "dim")
    if d not in (2, 3):
        if isinstance(dim, st.SearchStrategy):
            reject()
        raise InvalidArgument(f"occ_compatible=True needs dim 2 or 3 (OpenCASCADE curves"
                              f" live in 2-D or 3-D), got {d}")
    return d


def degrees(min_degree: int = 1, max_degree: int = 5) -> st.SearchStrategy[int]:
    """Polynomial degrees in ``[min_degree, max_degree]``.

    Examples
    --------
    >>> from splinecad.strategies import degrees
    >>> 1 <= degrees(1, 3).example() <= 3  # doctest: +SKIP
    True
    """
    if not 1 <= min_degree <= max_degree:
        raise InvalidArgument(
            f"need 1 <= min_degree <= max_degree, got {min_degree} and {max_degree}")
    return st.integers(min_degree, max_degree)


@st.composite
def _domains(draw: Callable[[st.SearchStrategy[Any]], Any]) -> tuple[float, float]:
    # starts on a grid of 1/1024 (no 1e-130-like starts next to a knot at 0)
    a = draw(st.integers(-2048, 2048)) / 1024.0
    length = draw(st.floats(0.5, 4.0, allow_nan=False))
    return a, a + length


def _place(draw: Callable[[st.SearchStrategy[Any]], Any], count: int, uniform: bool,
           ) -> FloatArray:
    """``count + 1`` increasing points from 0 to 1 with spacing ratios <= 4."""
    if uniform:
        return np.linspace(0.0, 1.0, count + 1)
    gaps = np.array(draw(st.lists(_SPACING, min_size=count, max_size=count)), dtype=float)
    pts = np.concatenate([[0.0], np.cumsum(gaps)])
    pts /= pts[-1]
    pts[-1] = 1.0
    return pts


def _interior_multiplicities(draw: Callable[[st.SearchStrategy[Any]], Any], total: int,
                             multiplicity: int) -> list[int]:
    """Multiplicities summing to ``total`` with at least one equal to ``multiplicity``."""
    mults = [multiplicity]
    left = total - multiplicity
    while left > 0:
        m = draw(st.integers(1, min(multiplicity, left)))
        mults.append(m)
        left -= m
    # put the chosen multiplicity at a drawn position
    pos = draw(st.integers(0, len(mults) - 1))
    mults[0], mults[pos] = mults[pos], mults[0]
    return mults


def _minimum_n(degree: int, kind: str, multiplicity: int) -> int:
    if kind == "repeated":
        return degree + 1 + multiplicity
    if kind == "nearly_coincident":
        return degree + 3
    return degree + 1


@st.composite
def knot_vectors(draw: Callable[[st.SearchStrategy[Any]], Any], n: IntLike, degree: IntLike,
                 kind: Kind | st.SearchStrategy[str] = "any", *,
                 multiplicity: IntLike | None = None, occ_compatible: bool = False,
                 ) -> FloatArray:
    """Flat knot vectors of ``n + degree + 1`` knots for ``n`` control points.

    Parameters
    ----------
    n, degree : int or strategy
        Number of control points and the degree.
    kind : str or strategy of str
        ``"uniform"`` (unclamped, equally spaced), ``"clamped_uniform"``,
        ``"clamped"`` (clamped ends, non-uniform interior), ``"unclamped"``
        (non-uniform, no repeated end knots), ``"repeated"`` (clamped, with
        an interior knot of multiplicity ``multiplicity``, 2 to
        ``degree + 1`` by default, and possibly others up to it),
        ``"nearly_coincident"`` (clamped, with interior knots ``1e-9`` apart),
        or ``"any"`` (one of these).
    multiplicity : int or strategy, optional
        For ``"repeated"``: the multiplicity of the repeated interior knot
        (at most ``degree + 1``; ``n`` must be at least
        ``degree + 1 + multiplicity``).
    occ_compatible : bool
        Only knot vectors OpenCASCADE accepts: interior multiplicities at
        most ``degree`` (a drawn multiplicity is capped, a fixed one above
        ``degree`` raises).

    Raises
    ------
    hypothesis.errors.InvalidArgument
        When a fixed ``n`` is too small for the kind (``degree + 1``;
        ``degree + 3`` for ``"nearly_coincident"``); an ``n`` drawn too small
        from a strategy discards the example instead.

    Examples
    --------
    >>> from hypothesis import given, settings
    >>> from splinecad import knots, strategies as sst
    >>> @given(sst.knot_vectors(6, 2, "repeated", multiplicity=3))
    ... @settings(max_examples=10, deadline=None)
    ... def test_mult(k):
    ...     assert knots.multiplicities(k[3:-3])[1].max() == 3
    >>> test_mult()
    """
    p = _occ_degree(draw, degree) if occ_compatible else _draw_int(draw, degree, "degree")
    nn = _draw_int(draw, n, "n")
    kname = _draw_kind(draw, kind)
    if kname == "any":
        kname = draw(st.sampled_from(KNOT_KINDS))
        if nn < _minimum_n(p, kname, 2):
            kname = "clamped"
    top = p if occ_compatible else p + 1  # the largest interior multiplicity allowed
    if kname == "repeated":
        if multiplicity is None:
            mult = draw(st.integers(min(2, top), max(min(2, top), min(top, nn - p - 1))))
        else:
            mult = _draw_int(draw, multiplicity, "multiplicity")
            if occ_compatible and isinstance(multiplicity, st.SearchStrategy):
                mult = min(mult, top)
        if not 1 <= mult <= top:
            raise InvalidArgument(
                f"multiplicity must be in [1, {'degree' if occ_compatible else 'degree + 1'}"
                f" = {top}]{' with occ_compatible=True' if occ_compatible else ''}, got {mult}")
    else:
        mult = 1
    if p >= 1 and nn < _minimum_n(p, kname, mult) and isinstance(n, st.SearchStrategy):
        reject()  # a drawn n too small for this kind: discard the example
    if p < 1 or nn < _minimum_n(p, kname, mult):
        raise InvalidArgument(
            f"{kname!r} knots of degree {p} with multiplicity {mult} need n >="
            f" {_minimum_n(p, kname, mult)} control points, got n = {nn}")
    a, b = draw(_domains())
    inner_count = nn - p - 1  # interior knots of a clamped vector
    if kname in ("uniform", "unclamped"):
        pts = _place(draw, nn + p, uniform=kname == "uniform")
        # map so that the domain knots[p] .. knots[n] is [a, b]
        lo, hi = pts[p], pts[nn]
        k = a + (pts - lo) * ((b - a) / (hi - lo))
        k[p], k[nn] = a, b
        return np.asarray(k, dtype=np.float64)
    if kname == "clamped_uniform":
        inner = np.linspace(a, b, inner_count + 2)[1:-1]
    elif kname == "clamped":
        inner = a + (b - a) * _place(draw, inner_count + 1, uniform=False)[1:-1]
    elif kname == "repeated":
        mults = _interior_multiplicities(draw, inner_count, mult)
        distinct = a + (b - a) * _place(draw, len(mults) + 1, uniform=False)[1:-1]
        inner = np.repeat(distinct, mults)
    else:  # nearly coincident
        n_pairs = draw(st.integers(1, max(1, inner_count // 2)))
        distinct = a + (b - a) * _place(draw, inner_count - n_pairs + 1, uniform=False)[1:-1]
        chosen = draw(st.lists(st.integers(0, distinct.size - 1), min_size=n_pairs,
                               max_size=n_pairs, unique=True))
        extra = distinct[chosen] + NEAR * (b - a)
        inner = np.sort(np.concatenate([distinct, extra]))
    return np.concatenate([np.full(p + 1, a), inner, np.full(p + 1, b)]).astype(np.float64)


def uniform_knots(n: IntLike, degree: IntLike) -> st.SearchStrategy[FloatArray]:
    """Unclamped, equally spaced knots (``knot_vectors(..., "uniform")``).

    Examples
    --------
    >>> from hypothesis import given, settings
    >>> from splinecad import strategies as sst
    >>> @given(sst.uniform_knots(6, 2))
    ... @settings(max_examples=5, deadline=None)
    ... def test_kind(k):
    ...     assert k.size == 9 and k[0] < k[1] < k[2]
    >>> test_kind()
    """
    return knot_vectors(n, degree, "uniform")


def clamped_uniform_knots(n: IntLike, degree: IntLike) -> st.SearchStrategy[FloatArray]:
    """Clamped (open) uniform knots (``knot_vectors(..., "clamped_uniform")``).

    Examples
    --------
    >>> from hypothesis import given, settings
    >>> from splinecad import strategies as sst
    >>> @given(sst.clamped_uniform_knots(6, 2))
    ... @settings(max_examples=5, deadline=None)
    ... def test_kind(k):
    ...     assert k[0] == k[2] < k[3]
    >>> test_kind()
    """
    return knot_vectors(n, degree, "clamped_uniform")


def clamped_knots(n: IntLike, degree: IntLike) -> st.SearchStrategy[FloatArray]:
    """Clamped, non-uniform knots (``knot_vectors(..., "clamped")``).

    Examples
    --------
    >>> from hypothesis import given, settings
    >>> from splinecad import strategies as sst
    >>> @given(sst.clamped_knots(6, 3))
    ... @settings(max_examples=5, deadline=None)
    ... def test_kind(k):
    ...     assert k[0] == k[3] and k[-1] == k[-4]
    >>> test_kind()
    """
    return knot_vectors(n, degree, "clamped")


def unclamped_knots(n: IntLike, degree: IntLike) -> st.SearchStrategy[FloatArray]:
    """Unclamped, non-uniform knots (``knot_vectors(..., "unclamped")``).

    Examples
    --------
    >>> from hypothesis import given, settings
    >>> from splinecad import strategies as sst
    >>> @given(sst.unclamped_knots(6, 3))
    ... @settings(max_examples=5, deadline=None)
    ... def test_kind(k):
    ...     assert k[0] < k[1]
    >>> test_kind()
    """
    return knot_vectors(n, degree, "unclamped")


def repeated_knots(n: IntLike, degree: IntLike,
                   multiplicity: IntLike | None = None) -> st.SearchStrategy[FloatArray]:
    """Clamped knots with a repeated interior knot (``knot_vectors(..., "repeated")``).

    Examples
    --------
    >>> from hypothesis import given, settings
    >>> from splinecad import strategies as sst
    >>> @given(sst.repeated_knots(6, 2, multiplicity=3))
    ... @settings(max_examples=5, deadline=None)
    ... def test_kind(k):
    ...     assert (k[3:-3] == k[3]).all()
    >>> test_kind()
    """
    return knot_vectors(n, degree, "repeated", multiplicity=multiplicity)


def nearly_coincident_knots(n: IntLike, degree: IntLike) -> st.SearchStrategy[FloatArray]:
    """Clamped knots with interior pairs 1e-9 apart (``knot_vectors(..., "nearly_coincident")``).

    Examples
    --------
    >>> from hypothesis import given, settings
    >>> from splinecad import strategies as sst
    >>> @given(sst.nearly_coincident_knots(6, 2))
    ... @settings(max_examples=5, deadline=None)
    ... def test_kind(k):
    ...     assert min(d for d in k[1:] - k[:-1] if d > 0) < 1e-8
    >>> test_kind()
    """
    return knot_vectors(n, degree, "nearly_coincident")


@st.composite
def control_points(draw: Callable[[st.SearchStrategy[Any]], Any], n: IntLike, dim: IntLike = 3,
                   *, bound: float = 10.0, generic: bool = False) -> FloatArray:
    """``(n, dim)`` control points with coordinates in ``[-bound, bound]``.

    With ``generic=True`` the points are drawn from a seeded uniform
    distribution, so that no two coincide and no ``dim + 1`` of them are
    affinely dependent (with probability one); use it for properties that
    hold only for generic data.  Otherwise Hypothesis chooses every
    coordinate, including the degenerate cases it favours (equal points,
    zeros).

    Examples
    --------
    >>> from hypothesis import given, settings
    >>> from splinecad import strategies as sst
    >>> @given(sst.control_points(4, 2, generic=True))
    ... @settings(max_examples=10, deadline=None)
    ... def test_shape(p):
    ...     assert p.shape == (4, 2) and abs(p).max() <= 10
    >>> test_shape()
    """
    nn = _draw_int(draw, n, "n")
    d = _draw_int(draw, dim, "dim")
    if generic:
        seed = draw(st.integers(0, 2**32 - 1))
        return np.random.default_rng(seed).uniform(-bound, bound, (nn, d))
    coords = draw(st.lists(st.floats(-bound, bound, allow_nan=False, allow_subnormal=False),
                           min_size=nn * d, max_size=nn * d))
    return np.array(coords, dtype=np.float64).reshape(nn, d)


@st.composite
def weights(draw: Callable[[st.SearchStrategy[Any]], Any], n: IntLike, *, low: float = 0.2,
            high: float = 5.0) -> FloatArray:
    """``(n,)`` positive NURBS weights in ``[low, high]``.

    Examples
    --------
    >>> from hypothesis import given, settings
    >>> from splinecad import strategies as sst
    >>> @given(sst.weights(5))
    ... @settings(max_examples=10, deadline=None)
    ... def test_positive(w):
    ...     assert w.shape == (5,) and (w >= 0.2).all()
    >>> test_positive()
    """
    nn = _draw_int(draw, n, "n")
    if not 0 < low <= high:
        raise InvalidArgument(f"need 0 < low <= high, got {low} and {high}")
    w = draw(st.lists(st.floats(low, high, allow_nan=False), min_size=nn, max_size=nn))
    return np.array(w, dtype=np.float64)


@st.composite
def curves(draw: Callable[[st.SearchStrategy[Any]], Any], degree: IntLike = _DEGREES,
           dim: IntLike = _DIMS, rational: bool | st.SearchStrategy[bool] = False,
           periodic: bool | st.SearchStrategy[bool] = False,
           kind: Kind | st.SearchStrategy[str] = "any", *,
           n: IntLike | None = None, multiplicity: IntLike | None = None,
           generic: bool = False, bound: float = 10.0,
           occ_compatible: bool = False) -> BSplineCurve:
    """B-spline or NURBS curves (:class:`~splinecad.BSplineCurve`).

    Parameters
    ----------
    degree, dim : int or strategy
    rational, periodic : bool or strategy of bools
        Whether to draw weights, and whether to build a closed curve through
        :func:`closed_curves` (then ``kind`` is ignored and ``multiplicity``
        is the interior multiplicity).
    kind : str or strategy of str
        The knot-vector kind, see :func:`knot_vectors`.
    n : int or strategy, optional
        Number of control points; by default the minimum the kind needs plus
        0 to 6.
    multiplicity : int or strategy, optional
        See :func:`knot_vectors`.
    generic, bound : see :func:`control_points`.
    occ_compatible : bool
        Only curves OpenCASCADE's ``Geom_BSplineCurve`` accepts (dimension 2
        or 3 -- the default ``dim`` then draws 2..3 --, degree <= 25, interior
        multiplicities <= degree).  Fixed arguments outside these raise
        :class:`hypothesis.errors.InvalidArgument`; drawn ones are discarded
        (multiplicities are capped).

    Examples
    --------
    >>> from hypothesis import given, settings
    >>> from hypothesis import strategies as st
    >>> from splinecad import strategies as sst
    >>> @given(sst.curves(degree=2, dim=3, rational=True, kind="clamped"))
    ... @settings(max_examples=10, deadline=None)
    ... def test_clamped_start(c):
    ...     assert c.is_rational and c.is_clamped
    >>> test_clamped_start()
    >>> @given(sst.curves(kind=st.sampled_from(["repeated", "clamped"]), occ_compatible=True))
    ... @settings(max_examples=10, deadline=None)
    ... def test_occ_accepts(c):
    ...     assert c.dim in (2, 3) and c.is_clamped
    >>> test_occ_accepts()
    """
    if draw(_strategy_bool(periodic, "periodic")):
        return draw(closed_curves(degree, dim, rational=rational, n=n,
                                  interior_multiplicity=multiplicity, generic=generic,
                                  bound=bound, occ_compatible=occ_compatible))
    if occ_compatible:
        p = _occ_degree(draw, degree)
        dim = _occ_dim(draw, dim)
    else:
        p = _draw_int(draw, degree, "degree")
    kname = _draw_kind(draw, kind)
    if n is None:
        if kname == "any":
            kname = draw(st.sampled_from(KNOT_KINDS))
        mult = 1
        top = p if occ_compatible else p + 1
        if kname == "repeated":
            if multiplicity is None:
                mult = draw(st.integers(min(2, top), top))
            else:
                mult = _draw_int(draw, multiplicity, "multiplicity")
                if occ_compatible and isinstance(multiplicity, st.SearchStrategy):
                    mult = min(mult, top)
        lo = _minimum_n(p, kname, mult)
        nn = draw(st.integers(lo, lo + 6))
        k = draw(knot_vectors(nn, p, cast(Kind, kname), multiplicity=mult,
                              occ_compatible=occ_compatible))
    else:
        nn = _draw_int(draw, n, "n")
        k = draw(knot_vectors(nn, p, cast(Kind, kname), multiplicity=multiplicity,
                              occ_compatible=occ_compatible))
    ctrl = draw(control_points(nn, dim, bound=bound, generic=generic))
    w = draw(weights(nn)) if draw(_strategy_bool(rational, "rational")) else None
    return BSplineCurve(ctrl, k, p, weights=w)


def _strategy_bool(value: Any, name: str) -> st.SearchStrategy[bool]:
    if isinstance(value, st.SearchStrategy):
        return value
    if not isinstance(value, (bool, np.bool_)):
        raise InvalidArgument(f"{name} must be a bool or a strategy of bools, got {value!r}")
    return st.just(bool(value))


@st.composite
def closed_curves(draw: Callable[[st.SearchStrategy[Any]], Any],
                  degree: IntLike = _DEGREES, dim: IntLike = _DIMS, *,
                  rational: bool | st.SearchStrategy[bool] = False, n: IntLike | None = None,
                  uniform: bool | st.SearchStrategy[bool] = _BOOLS,
                  seam_multiplicity: IntLike | None = None,
                  interior_multiplicity: IntLike | None = None,
                  generic: bool = False, bound: float = 10.0,
                  occ_compatible: bool = False) -> BSplineCurve:
    """Closed (periodic) curves built with :meth:`BSplineCurve.closed`.

    Parameters
    ----------
    degree, dim, n : int or strategy
        ``n`` distinct control points (default: ``degree + 1`` plus the
        multiplicities' needs plus 0 to 5).
    rational : bool or strategy
    uniform : bool or strategy
        Equally spaced period knots (non-uniform ones otherwise).
    seam_multiplicity : int or strategy, optional
        Multiplicity ``m`` of the seam knot, 1 to ``degree`` (default 1).
    interior_multiplicity : int or strategy, optional
        Multiplicity of one interior knot of the period, 1 to ``degree``
        (default 1: all interior knots simple).  Values drawn from a
        strategy are capped at ``degree``; a fixed value above it raises
        :class:`hypothesis.errors.InvalidArgument`.
    occ_compatible : bool
        Dimension 2 or 3 and degree <= 25 only (see :func:`curves`).

    Examples
    --------
    >>> from hypothesis import given, settings
    >>> from splinecad import strategies as sst
    >>> @given(sst.closed_curves(degree=3, dim=2, seam_multiplicity=2))
    ... @settings(max_examples=10, deadline=None)
    ... def test_wraps(c):
    ...     assert c.is_periodic and c.periodic_knots[1] == c.periodic_knots[0]
    >>> test_wraps()
    """
    if occ_compatible:
        p = _occ_degree(draw, degree)
        dim = _occ_dim(draw, dim)
    else:
        p = _draw_int(draw, degree, "degree")
    ms = 1 if seam_multiplicity is None else _draw_int(draw, seam_multiplicity,
                                                        "seam_multiplicity")
    mi = 1 if interior_multiplicity is None else _draw_int(draw, interior_multiplicity,
                                                           "interior_multiplicity")
    # multiplicities drawn from strategies are capped at the degree
    if isinstance(seam_multiplicity, st.SearchStrategy):
        ms = min(ms, p)
    if isinstance(interior_multiplicity, st.SearchStrategy):
        mi = min(mi, p)
    if not (1 <= ms <= p and 1 <= mi <= p):
        raise InvalidArgument(
            f"seam and interior multiplicities must be in [1, degree = {p}], got {ms} and {mi}")
    lo = max(p + 1, ms + mi + 1)
    nn = draw(st.integers(lo, lo + 5)) if n is None else _draw_int(draw, n, "n")
    if nn < lo and isinstance(n, st.SearchStrategy):
        reject()
    if nn < lo:
        raise InvalidArgument(
            f"a closed curve of degree {p} with seam multiplicity {ms} and interior"
            f" multiplicity {mi} needs n >= {lo}, got {nn}")
    a, b = draw(_domains())
    inner_count = nn - ms  # interior knot entries of one period
    if mi > 1:
        mults = _interior_multiplicities(draw, inner_count, mi)
    else:
        mults = [1] * inner_count
    is_uniform = draw(_strategy_bool(uniform, "uniform")) and mi == 1
    distinct = a + (b - a) * _place(draw, len(mults) + 1, uniform=is_uniform)[1:-1]
    tau = np.concatenate([np.full(ms, a), np.repeat(distinct, mults), np.full(ms, b)])
    ctrl = draw(control_points(nn, dim, bound=bound, generic=generic))
    w = draw(weights(nn)) if draw(_strategy_bool(rational, "rational")) else None
    return BSplineCurve.closed(ctrl, p, knots=tau, weights=w)


@st.composite
def parameters(draw: Callable[[st.SearchStrategy[Any]], Any], curve: BSplineCurve, *,
               at_knots: bool = True) -> float:
    """A parameter in ``curve.domain``: anywhere, at an end, or exactly at a knot.

    Examples
    --------
    >>> from hypothesis import given, settings
    >>> from splinecad import BSplineCurve, strategies as sst
    >>> c = BSplineCurve([[0.0], [1.0], [3.0]], [0, 0, 0, 1, 1, 1], 2)
    >>> @given(sst.parameters(c))
    ... @settings(max_examples=10, deadline=None)
    ... def test_inside(u):
    ...     assert 0.0 <= u <= 1.0
    >>> test_inside()
    """
    a, b = curve.domain
    inside = st.floats(a, b, allow_nan=False)
    if not at_knots:
        return float(draw(inside))
    k = curve.knots
    at = np.unique(k[(k >= a) & (k <= b)])
    choice = st.one_of(inside, st.sampled_from([float(x) for x in at]))
    return float(draw(choice))


@st.composite
def curves_and_parameters(draw: Callable[[st.SearchStrategy[Any]], Any],
                          curve_strategy: st.SearchStrategy[BSplineCurve] | None = None, *,
                          count: int = 5) -> tuple[BSplineCurve, FloatArray]:
    """A curve and ``count`` parameters in its domain (some exactly at knots).

    Examples
    --------
    >>> from hypothesis import given, settings
    >>> from splinecad import strategies as sst
    >>> @given(sst.curves_and_parameters(sst.curves(degree=2), count=3))
    ... @settings(max_examples=10, deadline=None)
    ... def test_eval(cu):
    ...     curve, u = cu
    ...     assert curve(u).shape == (3, curve.dim)
    >>> test_eval()
    """
    c = draw(curves() if curve_strategy is None else curve_strategy)
    u = [draw(parameters(c)) for _ in range(count)]
    return c, np.array(u, dtype=np.float64)
