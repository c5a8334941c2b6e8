"""A short real cross-check: splinecad vs scipy and OpenCASCADE on a few curves.

Interim main job until the full battery lands: builds clamped, unclamped,
rational and closed curves, evaluates them with derivatives, and compares with
OCCT's ``Geom_BSplineCurve`` (through OCP) and scipy's ``BSpline``.
"""

from __future__ import annotations

import numpy as np

from splinecad import BSplineCurve, knots


def _occ_curve(curve: BSplineCurve):  # type: ignore[no-untyped-def]
    from OCP.Geom import Geom_BSplineCurve
    from OCP.gp import gp_Pnt
    from OCP.TColgp import TColgp_Array1OfPnt
    from OCP.TColStd import TColStd_Array1OfInteger, TColStd_Array1OfReal

    if curve.is_periodic:
        poles_arr = curve.periodic_control_points
        assert curve.periodic_knots is not None
        flat = curve.periodic_knots
        w = curve.periodic_weights
    else:
        poles_arr = curve.control_points
        flat = curve.knots
        w = curve.weights
    distinct, mults = knots.multiplicities(flat)
    poles = TColgp_Array1OfPnt(1, len(poles_arr))
    for i, pt in enumerate(poles_arr):
        poles.SetValue(i + 1, gp_Pnt(*[float(x) for x in pt]))
    kn = TColStd_Array1OfReal(1, len(distinct))
    mu = TColStd_Array1OfInteger(1, len(distinct))
    for i, (k, m) in enumerate(zip(distinct, mults)):
        kn.SetValue(i + 1, float(k))
        mu.SetValue(i + 1, int(m))
    if w is None:
        return Geom_BSplineCurve(poles, kn, mu, curve.degree, curve.is_periodic)
    wa = TColStd_Array1OfReal(1, len(w))
    for i, x in enumerate(w):
        wa.SetValue(i + 1, float(x))
    return Geom_BSplineCurve(poles, wa, kn, mu, curve.degree, curve.is_periodic)


def run(seed: int = 0) -> int:
    from OCP.gp import gp_Pnt, gp_Vec

    rng = np.random.default_rng(seed)
    cases = {
        "clamped cubic": BSplineCurve(rng.normal(size=(12, 3)), knots.clamped_uniform(12, 3), 3),
        "unclamped quintic": BSplineCurve(rng.normal(size=(15, 3)),
                                          np.sort(rng.random(21)), 5),
        "rational quadratic": BSplineCurve(rng.normal(size=(9, 3)), knots.clamped_uniform(9, 2),
                                           2, weights=rng.uniform(0.5, 2, 9)),
        "closed cubic": BSplineCurve.closed(rng.normal(size=(8, 3)), 3),
    }
    worst_all = 0.0
    print(f"{'case':22s} {'vs OCCT D0..D2':>16s} {'vs scipy':>12s}")
    for name, c in cases.items():
        occ = _occ_curve(c)
        a, b = c.domain
        u = np.concatenate([[a, b], rng.uniform(a, b, 200), np.unique(c.knots[c.degree:-c.degree])])
        u = u[(u >= a) & (u <= b)]
        mine = c.derivatives(u, 2)
        ref = np.empty_like(mine)
        p, v1, v2 = gp_Pnt(), gp_Vec(), gp_Vec()
        for j, x in enumerate(u):
            occ.D2(float(x), p, v1, v2)
            ref[j, 0], ref[j, 1], ref[j, 2] = p.Coord(), v1.Coord(), v2.Coord()
        scale = np.abs(ref).reshape(len(u), -1).max(axis=0).reshape(3, 3).max(axis=1)
        err_occ = float((np.abs(mine - ref).max(axis=(0, 2)) / np.maximum(scale, 1e-300)).max())
        err_scipy = float("nan")
        if not c.is_rational:
            from scipy.interpolate import BSpline

            ref_s = BSpline(c.knots, c.control_points, c.degree)(u)
            err_scipy = float(np.abs(ref_s - mine[:, 0]).max() / c.size)
        worst_all = max(worst_all, err_occ, 0.0 if np.isnan(err_scipy) else err_scipy)
        print(f"{name:22s} {err_occ:16.2e} {err_scipy:12.2e}")
    ok = worst_all <= 1e-12
    print(f"worst relative error {worst_all:.2e}: {'PASS' if ok else 'FAIL'} (tolerance 1e-12)")
    return 0 if ok else 1
