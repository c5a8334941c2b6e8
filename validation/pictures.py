"""The report's pictures (matplotlib, PNG bytes): one per category, one per failure, one
per OCCT discrepancy kind (zoomed where it happens), and the strip plot of every figure.

Each picture is a dict ``{"section", "title", "png"}``; a picture that cannot
be drawn is reported as a problem, never fatal.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from splinecad._scale import vector_norm

#: At most this many failure pictures (the rest are in results.json).
MAX_FAILURE_PICTURES = 12


def _fig(rows: int = 1, cols: int = 2, size: tuple[float, float] = (9.0, 3.4)) -> Any:
    from splinecad.plot import _pyplot

    plt = _pyplot()
    return plt.subplots(rows, cols, figsize=size)


def _png(fig: Any) -> bytes:
    from splinecad.plot import _png as png

    fig.tight_layout()
    return png(fig)


def _occ_difference(curve: Any, u: np.ndarray) -> np.ndarray | None:
    """Relative difference of OCCT's D0..D3 from splinecad's at ``u`` (None without OCCT)."""
    try:
        from splinecad import occ

        g = occ.to_occ(curve)
        theirs = occ.occ_derivatives(g, u, 3)[..., : curve.dim]
    except Exception:
        return None
    mine = curve.derivatives(u, 3)
    mags = np.abs(mine).max(axis=(0, 2)) + 1e-300
    return np.asarray((vector_norm(theirs - mine, axis=-1) / mags).max(axis=-1))


def _zoom_picture(curve: Any, title: str, tolerance: float, *, u_star: float | None = None,
                  note: str = "") -> bytes:
    """Left: the curve with the place marked; right: OCCT vs splinecad around it."""
    from splinecad.plot import plot_curve

    fig, (left, right) = _fig()
    a, b = curve.domain
    u = np.linspace(a, b, 801)[:-1]
    diff = _occ_difference(curve, u)
    if u_star is None:
        u_star = float(u[int(np.argmax(diff))]) if diff is not None else (a + b) / 2
    u_star = min(max(float(u_star), a), b)
    plot_curve(curve, ax=left, title=title)
    p = curve(u_star)
    if curve.dim > 1:
        left.plot([p[0]], [p[1]], marker="o", ms=14, mfc="none", mec="magenta", mew=2,
                  ls="none", label=f"u = {u_star:.6g}")
        left.legend(fontsize=7, loc="best")
    half = (b - a) / 20
    lo, hi = max(a, u_star - half), min(b, u_star + half)
    uz = np.linspace(lo, hi, 401)
    uz = uz[uz < b]
    dz = _occ_difference(curve, uz)
    if dz is not None:
        right.semilogy(uz, np.maximum(dz, 1e-18), color="C3", lw=1,
                       label="OCCT vs splinecad, D0..D3 (relative)")
        right.axhline(tolerance, color="red", ls="--", lw=1, label=f"tolerance {tolerance:g}")
        right.axvline(u_star, color="magenta", lw=0.8, label=f"u = {u_star:.6g}")
        right.set_ylabel("relative difference")
    else:
        right.text(0.5, 0.5, "OCCT not available", ha="center", transform=right.transAxes)
    right.set_xlabel("parameter u (zoomed)")
    right.set_title(note or "where it happens", fontsize=9)
    right.legend(fontsize=7, loc="best")
    return _png(fig)


def _seam_picture(case: Any, title: str) -> bytes:
    """Periodic interpolation: OCCT's curve vs the C2 interpolant, and |D2| across the seam."""
    from splinecad.plot import plot_curve

    from . import discrepancies, occt

    pts, t = discrepancies._interpolation_data(case)
    mine = case.curve
    theirs = occt.interpolate(pts, t, periodic=True)
    fig, (left, right) = _fig()
    plot_curve(mine, ax=left, title=title, label="splinecad C2 interpolant", polygon=False)
    plot_curve(theirs, ax=left, label="OCCT GeomAPI_Interpolate", color="C1", polygon=False)
    left.plot(pts[:, 0], pts[:, 1], "k.", ms=6, label="points")
    left.legend(fontsize=7, loc="best")
    a, b = mine.domain
    period = b - a
    w = period / 6
    u = np.linspace(-w, w, 400)
    for curve, label, color in ((mine, "splinecad", "C0"), (theirs, "OCCT", "C1")):
        d2 = np.array([vector_norm(curve.derivatives(a + x if x >= 0 else b + x, 2,
                                                        side="right" if x >= 0 else "left")[2])
                       for x in u])
        right.plot(u, d2, color=color, label=f"|D2| {label}")
    right.axvline(0.0, color="magenta", lw=0.8, label="seam")
    right.set_xlabel("parameter distance from the seam")
    right.set_ylabel("|second derivative|")
    right.set_title("D2 across the seam: OCCT's jumps", fontsize=9)
    right.legend(fontsize=7, loc="best")
    return _png(fig)


def _continuity_picture(case: Any, title: str) -> bytes:
    """Measured continuity at each knot against OCCT's Continuity() claim."""
    from splinecad.continuity import continuity_report
    from splinecad.plot import plot_curve

    from . import occt

    c = case.curve
    fig, (left, right) = _fig()
    plot_curve(c, ax=left, title=title)
    rep = continuity_report(c)
    us = [e.u for e in rep]
    measured = [min(e.parametric, c.degree + 1) for e in rep]
    expected = [e.expected for e in rep]
    right.plot(us, measured, "o", color="C0", label="measured C^k")
    right.plot(us, expected, "x", color="C2", label="C^(p-m) from the multiplicity")
    claim = occt.continuity(occt.to_occ(c))
    claim = min(claim, c.degree + 1) if math.isfinite(claim) else c.degree + 1
    right.axhline(claim, color="red", ls="--", lw=1, label=f"OCCT Continuity() = C{int(claim)}")
    right.set_xlabel("knot u")
    right.set_ylabel("continuity order k")
    right.set_title("OCCT's claim vs the measured continuity", fontsize=9)
    right.legend(fontsize=7, loc="best")
    return _png(fig)


def _category_picture(case: Any) -> bytes:
    from splinecad.plot import plot_basis, plot_curve

    fig, (left, right) = _fig()
    c = case.curve
    if c.dim == 3:  # a 3-D curve on 3-D axes, not its (x, y) shadow
        left.remove()
        left = fig.add_subplot(1, 2, 1, projection="3d")
    plot_curve(c, ax=left, title=f"{case.category}/{case.index}: {case.description}"[:90],
               hulls=True)
    plot_basis(c.knots, c.degree, ax=right, title=f"basis functions, degree {c.degree}")
    return _png(fig)


def _strip_picture(cases: list[dict[str, Any]], checks: list[str], tolerance: float) -> bytes:
    from splinecad.plot import plot_errors

    labels, figures, tols = [], [], []
    for check in checks:
        vals, tol = [], None
        for c in cases:
            for r in c["checks"]:
                if r["check"] != check or r["status"] not in ("pass", "fail"):
                    continue
                try:
                    m = float(r["measured"])
                except (TypeError, ValueError):
                    continue
                if math.isfinite(m):
                    vals.append(m)
                    tol = r.get("tolerance") if tol is None else tol
        if vals:
            labels.append(check)
            figures.append(vals)
            tols.append(tol)
    fig, ax = _fig(1, 1, (9.0, 3.6))
    plot_errors(labels, figures, tolerance, ax=ax, tolerances=tols,
                title="every measured figure, per check (one dot per case)")
    return _png(fig)


def _parameter_of(result: dict[str, Any]) -> float | None:
    """Where a check saw its worst figure, when it says (``extra["u"]`` or ``["parameter"]``);
    otherwise the picture zooms where OCCT and splinecad differ most."""
    extra = result.get("extra") or {}
    for key in ("u", "parameter", "worst_u"):
        try:
            v = float(extra[key])
        except (KeyError, TypeError, ValueError):
            continue
        if math.isfinite(v):
            return v
    return None


def make_pictures(cases: list[dict[str, Any]], seed: int, checks: list[str], tolerance: float,
                  payload: dict[str, Any]) -> tuple[list[dict[str, Any]], list[str]]:
    """All the report's pictures and the problems met drawing them."""
    from .cases import make_case

    pics: list[dict[str, Any]] = []
    problems: list[str] = []

    def add(section: str, title: str, draw: Any) -> None:
        try:
            pics.append({"section": section, "title": title, "png": draw()})
        except Exception as exc:  # pictures are a nicety; report and go on
            problems.append(f"picture {title!r}: {type(exc).__name__}: {exc}")

    try:
        add("strip", "every measured figure per check",
            lambda: _strip_picture(cases, checks, tolerance))
    except Exception as exc:
        problems.append(f"strip plot: {exc}")
    first: dict[str, str] = {}
    for c in cases:
        if c["curve"] and c["category"] not in first:
            first[c["category"]] = c["name"]
    for cat, name in first.items():
        add("category", f"{cat}: {name}", lambda name=name: _category_picture(
            make_case(name, seed)))
    where = {(c["name"], r["check"]): _parameter_of(r) for c in cases for r in c["checks"]}
    for item in payload.get("failures", [])[:MAX_FAILURE_PICTURES]:
        name = item["case"]
        add("failure", f"FAIL {name} [{item['check']}]",
            lambda name=name, item=item: _zoom_picture(
                make_case(name, seed).curve, f"FAIL {name} [{item['check']}]", tolerance,
                u_star=where.get((name, item["check"])), note=item["text"][:70]))
    for k in payload.get("discrepancy_kinds", []):
        w = k["worst"]
        title = f"{k['title']}: {w['case']} [{w['check']}]"
        kind = k["kind"]

        def draw(kind: str = kind, w: dict[str, Any] = w, title: str = title) -> bytes:
            case = make_case(w["case"], seed)
            if kind == "periodic-interpolation":
                return _seam_picture(case, title)
            if kind == "continuity-claim":
                return _continuity_picture(case, title)
            return _zoom_picture(case.curve, title, tolerance, note=w["text"][:70])

        add("discrepancy", title, draw)
    return pics, problems
