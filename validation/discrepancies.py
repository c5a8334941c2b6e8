"""OCCT discrepancies grouped by kind, each with an explanation and a reproducer.

An OCCT discrepancy is a place where OpenCASCADE's result is wrong and
splinecad's is right (decided by an independent oracle: exact rational
arithmetic, the curve's own knot multiplicities, the C2 interpolation
conditions).  They do not fail the battery; they are reported by kind
(:data:`KINDS`), and for each kind :func:`snippet` writes a standalone Python
script (OCP only, no splinecad) that rebuilds the case's curve from its numbers
and prints OCCT's error.

A check may name the kind itself (``discrepancy_kind`` in the result dict, or
``extra["discrepancy_kind"]``); otherwise :func:`kind_of` classifies it by the
check's name.

Examples
--------
>>> kind_of({"check": "eval-knots", "occt_discrepancy": "OCCT's D1 is off by ..."})
'evaluation'
>>> KINDS["periodic-interpolation"].title
"OCCT's periodic interpolation is only C1 at the seam"
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from splinecad._scale import vector_norm


@dataclass(frozen=True)
class Kind:
    """One kind of OCCT discrepancy: a title and a one-line explanation."""

    name: str
    title: str
    explanation: str


KINDS: dict[str, Kind] = {k.name: k for k in (
    Kind("evaluation", "OCCT's evaluation loses accuracy",
         "Geom_BSplineCurve::D1..D3 (the point and derivatives they return) differ from"
         " the exact values (rational arithmetic on the same doubles) by more than the"
         " tolerance while splinecad's agree; seen at high degree (Value() may be right)."),
    Kind("continuity-claim", "OCCT's Continuity()/IsCN claim the wrong smoothness",
         "Continuity() and IsCN(n) are computed from the interior multiplicities only (the"
         " seam of a periodic curve is ignored, CN above C3): they claim more or less"
         " smoothness than the derivative jumps measured at the knots."),
    Kind("operation", "OCCT's InsertKnot/IncreaseDegree changed the curve",
         "Knot insertion and degree elevation must keep the geometry; OCCT's result is"
         " farther from the exact input curve than the tolerance (or has invalid poles),"
         " splinecad's is not."),
    Kind("remove-knot", "OCCT's RemoveKnot refuses (or moves the curve) where the knot is"
         " removable",
         "Geom_BSplineCurve::RemoveKnot(index, M, tol) with splinecad's tolerance refuses a"
         " removal that Tiller's algorithm (The NURBS Book A5.8) in exact arithmetic on the"
         " same doubles performs within it -- typically taking every copy of a knot of"
         " multiplicity degree - 1 out of a refined curve -- or its result moves the curve by"
         " more than the tolerance."),
    Kind("approximation", "OCCT's GeomAPI_PointsToBSpline misses its own tolerance",
         "GeomAPI_PointsToBSpline(points, degree, degree, C2, Tol3D) returns a curve farther"
         " than Tol3D from some of the points (measured with the global closest point),"
         " while splinecad's approximate_curve at the same tolerance is within it."),
    Kind("periodic-interpolation", "OCCT's periodic interpolation is only C1 at the seam",
         "GeomAPI_Interpolate(periodic=True) builds a cubic with seam multiplicity 2, so"
         " D2 jumps at the seam (cadquery issue #1818); the C2 periodic interpolant is the"
         " reference."),
    Kind("length", "OCCT's arc length misses the accuracy it was asked for",
         "GCPnts_AbscissaPoint::Length (and the parameter at a length) asked for 1e-12 is"
         " farther from scipy's adaptive quadrature than that, while splinecad's length"
         " agrees (seen at high degree; the default call is far coarser)."),
    Kind("local-properties", "OCCT's tangent/curvature lose accuracy",
         "GeomLProp_CLProps' tangent or curvature differ from the formulas on exact"
         " derivatives (rational arithmetic) by more than the propagated tolerance, while"
         " splinecad's agree (they inherit OCCT's D1/D2 accuracy at high degree)."),
    Kind("segment-snap", "OCCT's Segment moves an end onto a nearby knot",
         "Geom_BSplineCurve::Segment(t0, t1) with an end within about 1e-9 of a knot returns"
         " the piece from the knot instead (also with theTolerance = 1e-14), so the piece"
         " starts elsewhere than asked; splinecad's segment keeps t0 and t1."),
    Kind("reverse-domain", "OCCT's Reverse of an unclamped curve leaves ReversedParameter wrong",
         "Geom_BSplineCurve::Reverse reflects the whole flat knot vector, while"
         " ReversedParameter(u) reflects the domain: on an unclamped curve the reversed"
         " curve at ReversedParameter(u) is not the point at u (exact arithmetic)."),
    Kind("composite-curve", "OCCT's CompCurveToBSplineCurve moves the chain",
         "GeomConvert_CompCurveToBSplineCurve's result is farther from the pieces than its"
         " tolerance (exact arithmetic), or it fails."),
    Kind("approximation", "OCCT's ApproxCurve misses a curve of its own degree",
         "GeomConvert_ApproxCurve at degree p, asked for 1e-9 of the size, deviates far more"
         " from a polynomial curve that is exactly of degree p (an elevated one), where"
         " splinecad's degree reduction (The NURBS Book A5.11) gives the curve back."),
    Kind("projection", "OCCT's projection returns a local minimum",
         "GeomAPI_ProjectPointOnCurve's nearest point is farther than the global minimum"
         " splinecad finds (checked against dense sampling): OCCT's search misses the"
         " nearest orthogonal projection, or only orthogonal ones are considered."),
)}

_BY_CHECK = {"eval-random": "evaluation", "eval-knots": "evaluation",
             "continuity": "continuity-claim", "insert-knot": "operation",
             "elevate-degree": "operation", "interpolation": "periodic-interpolation",
             "continuity-api": "remove-knot", "remove-knot": "remove-knot",
             "length": "length", "geometry": "local-properties",
             "closest-point": "projection", "segment": "segment-snap",
             "reversed": "reverse-domain", "join": "composite-curve",
             "reduce-degree": "approximation"}


def kind_of(result: dict[str, Any]) -> str:
    """The kind of one check result's discrepancy (see the module doc)."""
    named = result.get("discrepancy_kind") or (result.get("extra") or {}).get(
        "discrepancy_kind")
    if isinstance(named, str) and named:
        return named
    return _BY_CHECK.get(str(result.get("check")), str(result.get("check")))


def describe(kind: str) -> Kind:
    """The :class:`Kind` of a name (a generic one for kinds this module does not know)."""
    return KINDS.get(kind) or Kind(kind, f"OCCT discrepancy in {kind}",
                                   "OCCT's result disagrees with the independent oracle"
                                   " while splinecad's agrees (see each case's text).")


def group(cases: list[dict[str, Any]]) -> dict[str, list[dict[str, Any]]]:
    """kind -> the discrepancies of that kind (``case``, ``check``, ``text``, ``figure``),
    worst first."""
    out: dict[str, list[dict[str, Any]]] = {}
    for case in cases:
        for r in case["checks"]:
            if not r.get("occt_discrepancy"):
                continue
            fig = r.get("occt_figure")
            try:
                figure = float(fig) if fig is not None else None
            except (TypeError, ValueError):
                figure = None
            out.setdefault(kind_of(r), []).append({
                "case": case["name"], "check": r["check"], "text": r["occt_discrepancy"],
                "figure": figure})
    for items in out.values():
        items.sort(key=lambda i: -(i["figure"] or 0.0))
    return out


# -- reproducers -------------------------------------------------------------------------
_BUILD = '''
from OCP.Geom import Geom_BSplineCurve
from OCP.gp import gp_Pnt
from OCP.TColgp import TColgp_Array1OfPnt
from OCP.TColStd import TColStd_Array1OfInteger, TColStd_Array1OfReal


def array(cls, values):
    out = cls(1, len(values))
    for i, v in enumerate(values, 1):
        out.SetValue(i, v)
    return out


def make_curve():
    """The case's curve in OCCT's form (distinct knots and multiplicities)."""
    pts = TColgp_Array1OfPnt(1, len(poles))
    for i, (x, y, z) in enumerate(poles, 1):
        pts.SetValue(i, gp_Pnt(x, y, z))
    args = [pts] + ([array(TColStd_Array1OfReal, weights)] if weights else [])
    args += [array(TColStd_Array1OfReal, knots), array(TColStd_Array1OfInteger, mults),
             degree, periodic]
    return Geom_BSplineCurve(*args)
'''

_EXACT = '''
from fractions import Fraction


def exact_value(u):
    """C(u) by de Boor's algorithm in exact rational arithmetic on the same doubles
    (the curve as a flat knot vector: flat_knots, flat_poles, flat_weights)."""
    p, t = degree, [Fraction(x) for x in flat_knots]
    n = len(flat_poles)
    u = Fraction(u)
    k = max(i for i in range(p, n) if t[i] <= u and t[i] < t[i + 1]) if u < t[n] else \\
        max(i for i in range(p, n) if t[i] < t[i + 1])
    w = [Fraction(x) for x in flat_weights] if flat_weights else [Fraction(1)] * n
    d = [[Fraction(c) * w[j] for c in flat_poles[j]] + [w[j]] for j in range(k - p, k + 1)]
    for r in range(1, p + 1):
        for j in range(p, r - 1, -1):
            i = j + k - p
            a = (u - t[i]) / (t[i + p + 1 - r] - t[i])
            d[j] = [(1 - a) * x + a * y for x, y in zip(d[j - 1], d[j])]
    *xyz, wt = d[p]
    return [float(c / wt) for c in xyz]
'''


def _floats(a: Any) -> str:
    return repr(np.asarray(a, dtype=np.float64).tolist())


def _curve_data(curve: Any) -> str:
    """Python source defining OCCT's arrays of ``curve`` (read back from OCCT itself)."""
    from splinecad import occ

    g = occ.to_occ(curve)
    poles = [[g.Pole(i).X(), g.Pole(i).Y(), g.Pole(i).Z()] for i in range(1, g.NbPoles() + 1)]
    weights = ([g.Weight(i) for i in range(1, g.NbPoles() + 1)] if g.IsRational() else None)
    knots = [g.Knot(i) for i in range(1, g.NbKnots() + 1)]
    mults = [g.Multiplicity(i) for i in range(1, g.NbKnots() + 1)]
    scale = max(curve.size, float(np.abs(curve.control_points).max()))
    ctrl = np.asarray(curve.control_points)
    if curve.dim == 2:
        ctrl = np.hstack([ctrl, np.zeros((ctrl.shape[0], 1))])
    fw = None if curve.weights is None else _floats(curve.weights)
    return (f"degree = {curve.degree}\nperiodic = {curve.is_periodic}\n"
            f"poles = {_floats(poles)}\nweights = {None if weights is None else _floats(weights)}"
            f"\nknots = {_floats(knots)}\nmults = {mults!r}\n"
            f"# the same curve as a flat (unwrapped) knot vector, for the exact reference\n"
            f"flat_knots = {_floats(curve.knots)}\nflat_poles = {_floats(ctrl)}\n"
            f"flat_weights = {fw}\n"
            f"scale = {scale!r}  # the curve's size: errors below are relative to it\n"
            f"TOL = 1e-12\n")


def _header(kind: str, case: Any) -> str:
    k = describe(kind)
    return (f'"""{k.title}: case {case.category}/{case.index} of `splinecad validate`'
            f' (seed {case.seed}).\n\n{k.explanation}\n\nCase: {case.description}.\n'
            'Standalone: needs only OCP (pip install cadquery-ocp), not splinecad.\n"""\n')


def _worst_parameters(curve: Any, count: int = 3) -> list[float]:
    """Parameters where OCCT's D0..D3 differ most from splinecad's (random ones and knots)."""
    from splinecad import occ

    a, b = curve.domain
    rng = np.random.default_rng(0)
    u = np.concatenate([rng.uniform(a, b, 200), np.unique(curve.knots)])
    u = u[(u >= a) & (u < b)]
    g = occ.to_occ(curve)
    theirs = occ.occ_derivatives(g, u, 3)[..., : curve.dim]  # D3's point, as the checks use
    mine = curve.derivatives(u, 3)
    mags = np.abs(mine).max(axis=(0, 2)) + 1e-300
    diff = (vector_norm(theirs - mine, axis=-1) / mags).max(axis=-1)
    return [float(x) for x in u[np.argsort(diff)[::-1][:count]]]


def snippet(kind: str, case: Any) -> str | None:
    """A standalone OCP script that prints OCCT's error on ``case`` (None if not known)."""
    c = case.curve
    head = _header(kind, case)
    if kind == "evaluation":
        us = _worst_parameters(c)
        return head + _BUILD + _EXACT + "\n" + _curve_data(c) + f'''
curve = make_curve()
from OCP.gp import gp_Vec

worst = 0.0
for u in {us!r}:
    p, v1, v2, v3 = gp_Pnt(), gp_Vec(), gp_Vec(), gp_Vec()
    curve.D3(u, p, v1, v2, v3)  # the point D3 returns with the derivatives
    q = curve.Value(u)
    exact = exact_value(u)
    d3, value = [p.X(), p.Y(), p.Z()], [q.X(), q.Y(), q.Z()]
    err = sum((x - y) ** 2 for x, y in zip(d3, exact)) ** 0.5 / scale
    err_value = sum((x - y) ** 2 for x, y in zip(value, exact)) ** 0.5 / scale
    worst = max(worst, err)
    print(f"u = {{u!r}}:\\n  exact      {{exact}}\\n  OCCT D3    {{d3}}  relative error {{err:.3e}}"
          f"\\n  OCCT Value {{value}}  relative error {{err_value:.3e}}")
print(f"OCCT's worst relative error {{worst:.3e}} (tolerance {{TOL:g}}):",
      "OCCT discrepancy reproduced" if worst > TOL else "not reproduced")
'''
    if kind == "continuity-claim":
        return head + _BUILD + "\n" + _curve_data(c) + '''
curve = make_curve()
n = curve.NbKnots()


def jump(ul, left, ur, right, k):
    """|D^k(u-) - D^k(u+)| relative to the larger magnitude (LocalDN picks the span)."""
    a, b = curve.LocalDN(ul, *left, k), curve.LocalDN(ur, *right, k)
    return a.Subtracted(b).Magnitude() / max(a.Magnitude(), b.Magnitude(), 1e-300)


# (left parameter, left span, right parameter, right span, multiplicity) per interior knot
sites = [(curve.Knot(i), (i - 1, i), curve.Knot(i), (i, i + 1), curve.Multiplicity(i))
         for i in range(2, n)]
if periodic:  # the seam: left limit at the last knot, right limit at the first
    sites.append((curve.Knot(n), (n - 1, n), curve.Knot(1), (1, 2), curve.Multiplicity(1)))
measured = "inf"
for ul, left, ur, right, m in sites:
    for k in range(1, degree + 1):
        j = jump(ul, left, ur, right, k)
        if j > 1e-9:
            print(f"knot u = {ur!r} (multiplicity {m}): D{k} jumps by {j:.3e} (relative)")
            measured = k - 1 if measured == "inf" else min(measured, k - 1)
            break
claim = {"GeomAbs_C0": 0, "GeomAbs_C1": 1, "GeomAbs_C2": 2, "GeomAbs_C3": 3}.get(
    curve.Continuity().name, "inf")
print("Continuity():", curve.Continuity(), "  measured: C%s" % measured)
wrong = claim == "inf" and measured != "inf" or (
    claim != "inf" and measured != "inf" and claim > measured)
print("OCCT claims C%s, measured C%s:" % (claim, measured),
      "OCCT discrepancy reproduced" if wrong else "not reproduced")
print("IsCN(n):", {k: curve.IsCN(k) for k in range(0, degree + 2)})
'''
    if kind == "operation":
        return head + _BUILD + _EXACT + "\n" + _curve_data(c) + '''
import random

random.seed(0)
a, b = knots[0], knots[-1]
samples = [a + (b - a) * random.random() for _ in range(20)]
exact = [exact_value(u) for u in samples]


def moved(curve):
    """Largest distance of the changed curve from the exact input curve, relative."""
    worst = 0.0
    for u, e in zip(samples, exact):
        p = curve.Value(u)
        d = sum((x - y) ** 2 for x, y in zip((p.X(), p.Y(), p.Z()), e)) ** 0.5 / scale
        worst = max(worst, d if d == d else float("inf"))
    return worst


results = []
for q in range(degree + 1, min(degree + 3, 25) + 1):
    curve = make_curve()
    curve.IncreaseDegree(q)
    results.append((moved(curve), f"IncreaseDegree({q})"))
for u in sorted(set(knots[1:-1] + [a + (b - a) * f for f in (0.21, 0.5, 0.73)])):
    for times in range(1, degree + 1):
        curve = make_curve()
        curve.InsertKnot(u, times, 0.0, True)
        results.append((moved(curve), f"InsertKnot({u!r}, {times})"))
worst, what = max(results)
print(f"worst: {what} moves the curve by {worst:.3e} of its size (tolerance {TOL:g}):",
      "OCCT discrepancy reproduced" if worst > TOL else "not reproduced")
'''
    if kind == "periodic-interpolation":
        pts, t = _interpolation_data(case)
        if pts is None:
            return None
        pts3 = np.hstack([pts, np.zeros((pts.shape[0], 3 - pts.shape[1]))]) \
            if pts.shape[1] < 3 else pts
        return head + f'''
from OCP.GeomAPI import GeomAPI_Interpolate
from OCP.gp import gp_Pnt
from OCP.TColgp import TColgp_HArray1OfPnt
from OCP.TColStd import TColStd_HArray1OfReal

points = {_floats(pts3)}
parameters = {_floats(t)}  # one more than the points: where the loop closes
hp = TColgp_HArray1OfPnt(1, len(points))
for i, (x, y, z) in enumerate(points, 1):
    hp.SetValue(i, gp_Pnt(x, y, z))
hu = TColStd_HArray1OfReal(1, len(parameters))
for i, u in enumerate(parameters, 1):
    hu.SetValue(i, u)
interp = GeomAPI_Interpolate(hp, hu, True, 1e-12)
interp.Perform()
curve = interp.Curve()
a, b = curve.FirstParameter(), curve.LastParameter()
start, end = curve.DN(a, 2), curve.DN(b, 2)  # DN(last) is the left limit at the seam
jump = start.Subtracted(end).Magnitude() / max(start.Magnitude(), end.Magnitude())
print(f"seam multiplicity {{curve.Multiplicity(1)}}, Continuity() {{curve.Continuity()}}")
print(f"D2 at the seam: start {{start.Coord()}}, end {{end.Coord()}}: jumps by {{jump:.3e}}",
      "(relative): only C1, OCCT discrepancy reproduced" if jump > 1e-9 else "(C2)")
'''
    return None


def _interpolation_data(case: Any) -> tuple[Any, Any]:
    d = case.data
    if "points" not in d:
        return None, None
    pts = np.asarray(d["points"], dtype=np.float64)
    style = d.get("parameters", "chord")
    if not isinstance(style, str):
        return pts, np.asarray(style, dtype=np.float64)
    q = np.vstack([pts, pts[:1]])
    chords = vector_norm(np.diff(q, axis=0), axis=-1)
    steps = {"uniform": np.ones_like(chords), "chord": chords,
             "centripetal": np.sqrt(chords)}[style]
    a, b = case.curve.domain
    cum = np.concatenate([[0.0], np.cumsum(steps)])
    t = a + (b - a) * cum / cum[-1]
    t[-1] = b
    return pts, t
