"""What a check returns, the shared per-case context, and the numeric helpers.

Every figure is relative: point errors are divided by the curve's scale
(:func:`scale_of`: the larger of ``curve.size`` and the largest absolute control
point coordinate, since float64 coordinates carry rounding proportional to
their magnitude), and a derivative of order k by the largest magnitude that
derivative reaches on the curve's samples (at least ``size / length**k`` on a
domain of that length: derivatives do not depend on the curve's position).
The tolerance is :data:`TOL`.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from splinecad import BSplineCurve
from splinecad import knots as _knots
from splinecad._scale import vector_norm

from .. import occt
from ..cases import Case, rng_for

FloatArray = NDArray[np.float64]

#: Relative tolerance of every check (relative to the curve's scale).
TOL = 1e-12

#: Random parameters per case for evaluation checks.
N_RANDOM = 40

PASS, FAIL, NA, SKIP, ERROR = "pass", "fail", "n/a", "skip", "error"


@dataclass
class CheckResult:
    """What one check measured on one case.

    ``status`` is "pass", "fail", "n/a" (the check does not apply), "skip"
    (a module it needs is not available) or "error" (the check raised; counts
    as a failure).  ``occt_discrepancy`` describes where the reference itself
    is wrong, as exact arithmetic decides (with the measured figure in
    ``occt_figure``): that is not a splinecad failure.  ``discrepancy_of``
    names that reference ("OCCT", or "scipy" for the scipy oracle) and
    ``discrepancy_kind`` what is wrong: "accuracy" (a value outside its
    condition-aware bound), "remove-knot" (a knot-removal verdict or poles),
    "continuity-claim" (Continuity()/IsCN), "invalid-result", "geometry".
    """

    check: str
    status: str
    measured: float | None = None
    tolerance: float | None = None
    quantity: str = ""
    count: int = 0
    detail: str = ""
    occt_discrepancy: str | None = None
    occt_figure: float | None = None
    extra: dict[str, Any] = field(default_factory=dict)
    discrepancy_of: str | None = None
    discrepancy_kind: str | None = None

    def to_dict(self) -> dict[str, Any]:
        d = asdict(self)
        for key in ("measured", "tolerance", "occt_figure"):
            v = d[key]
            if v is not None and not math.isfinite(v):
                d[key] = str(v)
        return d


def result(check: str, measured: float, quantity: str, *, tol: float = TOL, count: int = 0,
           detail: str = "", **kw: Any) -> CheckResult:
    """A pass/fail result from a measured figure and its tolerance."""
    ok = bool(np.isfinite(measured)) and measured <= tol
    return CheckResult(check, PASS if ok else FAIL, float(measured), tol, quantity, count,
                       detail, **kw)


def not_applicable(check: str, why: str) -> CheckResult:
    return CheckResult(check, NA, detail=why)


def skipped(check: str, why: str) -> CheckResult:
    return CheckResult(check, SKIP, detail=why)


def scale_of(curve: BSplineCurve) -> float:
    """The curve's size for relative figures (see the module docstring)."""
    c = curve.control_points
    return max(curve.size, float(np.abs(c).max()), np.finfo(float).tiny)


class Context:
    """One case with what several checks share: samples, the OCCT curve, magnitudes."""

    def __init__(self, case: Case) -> None:
        self.case = case
        self.curve = case.curve
        self.scale = scale_of(case.curve)
        a, b = case.curve.domain
        self.a, self.b = a, b
        self.length = b - a
        self._occ: Any = None
        self._occ_reason: str | None = None
        self._occ_built = False
        self._mags: FloatArray | None = None

    def rng(self, check: str) -> np.random.Generator:
        return rng_for(f"{self.case.category}:{check}", self.case.index, self.case.seed)

    # OCCT ---------------------------------------------------------------------------
    @property
    def occ_reason(self) -> str | None:
        """Why this case has no OCCT counterpart (None if it has one)."""
        self._build_occ()
        return self._occ_reason

    @property
    def occ(self) -> Any:
        self._build_occ()
        return self._occ

    def _build_occ(self) -> None:
        if self._occ_built:
            return
        self._occ_built = True
        if not occt.available():
            self._occ_reason = "OCP (OpenCASCADE) is not installed"
            return
        reason = occt.limitation(self.curve)
        if reason is not None:
            self._occ_reason = f"OCCT cannot hold this curve: {reason}"
            return
        self._occ = occt.to_occ(self.curve)

    # parameters ---------------------------------------------------------------------
    def random_parameters(self, check: str, n: int = N_RANDOM) -> FloatArray:
        return np.sort(self.rng(check).uniform(self.a, self.b, n))

    def knot_values(self) -> FloatArray:
        """The distinct knots in the closed domain [a, b]."""
        d, _ = _knots.multiplicities(self.curve.knots)
        return d[(d >= self.a) & (d <= self.b)]

    def interior_knots(self) -> tuple[FloatArray, NDArray[np.intp]]:
        """Distinct interior knots and multiplicities; a closed curve's seam comes first."""
        c = self.curve
        if c.is_periodic:
            tau = c.periodic_knots
            assert tau is not None
            d, m = _knots.multiplicities(tau)
            return d[:-1], m[:-1]
        d, m = _knots.multiplicities(c.knots)
        sel = (d > self.a) & (d < self.b)
        return d[sel], m[sel]

    def magnitudes(self, order: int = 3) -> FloatArray:
        """Per derivative order k: the largest |D^k| on samples, at least scale / length**k."""
        if self._mags is None or self._mags.size < order + 1:
            u = np.concatenate([self.random_parameters("magnitudes", 200), self.knot_values()])
            right = self.curve.derivatives(u, order)
            left = self.curve.derivatives(u, order, side="left")
            m = np.maximum(vector_norm(right, axis=-1).max(axis=0),
                           vector_norm(left, axis=-1).max(axis=0))
            # derivatives do not depend on where the curve lies: their floor is the
            # curve's size, the position's magnitude only matters for the points
            size = max(self.curve.size, np.finfo(float).tiny)
            floor = size / self.length ** np.arange(order + 1)
            floor[0] = self.scale
            self._mags = np.maximum(m, floor)
        return self._mags[: order + 1]


def relative_errors(ctx: Context, mine: FloatArray, ref: FloatArray) -> FloatArray:
    """Per derivative order: max |mine - ref| over the samples / the order's magnitude.

    ``mine`` and ``ref`` have shape ``(m, orders, dim)``; a 3D reference is
    compared on the curve's ``dim`` coordinates and must vanish on the others.
    """
    orders = mine.shape[1]
    d = mine.shape[2]
    diff = vector_norm(mine - ref[..., :d], axis=-1).max(axis=0)
    if ref.shape[2] > d:
        diff = np.maximum(diff, vector_norm(ref[..., d:], axis=-1).max(axis=0))
    mags = np.maximum(ctx.magnitudes(orders - 1),
                      vector_norm(ref[..., :d], axis=-1).max(axis=0))
    return np.asarray(diff / mags, dtype=np.float64)


def line_distance(points: FloatArray, origin: FloatArray, direction: FloatArray) -> FloatArray:
    """Distances of points from the line through ``origin`` along unit ``direction``."""
    x = points - origin
    along = x @ direction
    return np.asarray(vector_norm(x - along[..., None] * direction, axis=-1))
