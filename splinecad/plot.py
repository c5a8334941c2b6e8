"""Pictures of curves: pyvista off-screen renders and matplotlib plots, as PNG bytes.

- :func:`render_curve`: the curve, its control polygon, its knots (points on
  the curve) and the convex hull of each segment's control points, rendered
  off-screen with pyvista (no display needed), with a legend; given a
  matplotlib ``ax=`` it draws there instead (:func:`plot_curve`);
- :func:`plot_curve`: the same on a matplotlib axes (2-D, or 3-D axes);
- :func:`plot_basis`: the basis functions N_{i,p} of a knot vector (matplotlib);
- :func:`plot_errors`: measured figures against their tolerance, log scale,
  exact zeros on their own labeled row.

Every matplotlib function takes an optional ``ax=``: it then draws on that
axes (of the caller's figure) and returns it; without one it returns PNG bytes.

pyvista and matplotlib are imported inside the functions, so importing this
module is cheap.

Examples
--------
>>> from splinecad import BSplineCurve, knots
>>> from splinecad.plot import plot_basis
>>> png = plot_basis(knots.clamped_uniform(6, 3), 3)
>>> png[:8] == b"\\x89PNG\\r\\n\\x1a\\n"
True
"""

from __future__ import annotations

import contextlib
import io
import sys
from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from ._inputs import as_degree, as_float_array
from .bspline import BSplineCurve
from .errors import KnotVectorError, SplineError

__all__ = ["render_curve", "plot_curve", "plot_basis", "plot_errors", "plot_curvature_comb"]


def _view_frame(points: np.ndarray) -> tuple[np.ndarray, float]:
    """Centre of the bounding box and a power-of-two scale of its half-size (overflow-free)."""
    lo = points.min(axis=0)
    hi = points.max(axis=0)
    origin = lo / 2 + hi / 2
    half = float(np.max(hi / 2 - lo / 2))
    if not half > 0:
        half = float(np.max(np.abs(origin))) or 1.0
    return origin, float(2.0 ** np.frexp(half)[1])


def _to_frame(x: np.ndarray, origin: np.ndarray, scale: float) -> np.ndarray:
    """``(x - origin) / scale`` without overflow in the difference (scale is a power of two)."""
    return x / scale - origin / scale


def _hull_faces(points: np.ndarray) -> tuple[np.ndarray, np.ndarray] | None:
    """Vertices and pyvista face array of the convex hull of points (None if degenerate)."""
    from scipy.spatial import ConvexHull, QhullError

    c = points.mean(axis=0)
    _, s, vt = np.linalg.svd(points - c, full_matrices=False)
    scale = max(float(np.abs(points).max()), 1e-300)
    rank = int(np.count_nonzero(s > 1e-9 * scale))
    try:
        if rank >= 3:
            hull = ConvexHull(points)
            faces = np.hstack([np.full((len(hull.simplices), 1), 3), hull.simplices]).ravel()
            return points, faces
        if rank == 2:
            y = (points - c) @ vt[:2].T
            hull = ConvexHull(y)
            ring = hull.vertices
            return points, np.concatenate([[len(ring)], ring])
    except QhullError:
        return None
    return None


def render_curve(curve: BSplineCurve, *, window_size: tuple[int, int] = (640, 480),
                 hulls: bool = True, title: str | None = None, ax: Any = None) -> Any:
    """An off-screen pyvista render of a 2D or 3D curve as PNG bytes.

    The curve is drawn in black, the control polygon in blue with its points,
    the knots as red points on the curve and each segment's convex hull
    (of its degree + 1 control points) as a translucent surface; a legend
    names them and the camera frames the curve tightly.  With a matplotlib
    ``ax`` the curve is drawn on it by :func:`plot_curve` (and ``ax`` returned).

    Examples
    --------
    >>> from splinecad import BSplineCurve, knots
    >>> c = BSplineCurve([[0, 0], [1, 2], [3, 2], [4, 0]], knots.clamped_uniform(4, 3), 3)
    >>> render_curve(c, window_size=(200, 150))[:4] == b"\\x89PNG"
    True
    """
    if ax is not None:
        return plot_curve(curve, ax=ax, title=title, hulls=hulls)
    import pyvista as pv
    from PIL import Image

    with contextlib.suppress(Exception):  # no "bad X server connection" noise off-screen
        pv.vtk_verbosity("off")

    def pad(a: np.ndarray) -> np.ndarray:
        a = np.asarray(a, dtype=np.float64)
        if a.shape[-1] == 3:
            return a
        out = np.zeros(a.shape[:-1] + (3,))
        out[..., : a.shape[-1]] = a[..., :3]
        return out

    if not isinstance(curve, BSplineCurve):
        raise SplineError(f"curve must be a BSplineCurve, got {type(curve).__name__}")
    a, b = curve.domain
    u = np.linspace(a, b, 600)
    distinct = np.unique(curve.knots)
    distinct = distinct[(distinct >= a) & (distinct <= b)]
    # VTK works in squared lengths (bounds, picking, normals) and crashes on data near the
    # ends of the float range: draw the picture of the same curve moved to the origin and
    # scaled by a power of two (the view frames the curve, so the picture is the same)
    origin, scale = _view_frame(curve.control_points)
    pts = pad(_to_frame(curve(u), origin, scale))
    ctrl = pad(_to_frame(curve.control_points, origin, scale))
    knots_xyz = pad(_to_frame(curve(distinct), origin, scale))
    plotter = pv.Plotter(off_screen=True, window_size=list(window_size))
    plotter.set_background("white")  # type: ignore[arg-type]
    plotter.add_mesh(pv.lines_from_points(pts), color="black", line_width=3)
    plotter.add_mesh(pv.lines_from_points(ctrl), color="royalblue", line_width=1)
    plotter.add_points(ctrl, color="royalblue", point_size=7, render_points_as_spheres=True)
    plotter.add_points(knots_xyz, color="red", point_size=9, render_points_as_spheres=True)
    if hulls:
        p = curve.degree
        k = curve.knots
        for j in range(p, curve.n_control):
            if not k[j] < k[j + 1]:
                continue
            hull = _hull_faces(ctrl[j - p: j + 1])
            if hull is not None:
                plotter.add_mesh(pv.PolyData(hull[0], hull[1]), color="orange", opacity=0.12)
    if title:
        plotter.add_text(title, font_size=9, color="black")
    legend = [["curve", "black"], ["control polygon", "royalblue"], ["knots", "red"]]
    if hulls:
        legend.append(["convex hulls", "orange"])
    plotter.add_legend(legend, bcolor="white", size=(0.28, 0.2),  # type: ignore[arg-type]
                       loc="lower right")
    if curve.dim < 3:
        plotter.view_xy()  # type: ignore[call-arg]
    else:
        plotter.view_isometric()  # type: ignore[call-arg]
    plotter.reset_camera()  # type: ignore[call-arg]
    plotter.camera.zoom(1.25)
    img = plotter.screenshot(None, return_img=True)
    plotter.close()
    buf = io.BytesIO()
    Image.fromarray(np.asarray(img)).save(buf, format="PNG")
    return buf.getvalue()


def _png(fig: object) -> bytes:
    import matplotlib.pyplot as plt

    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=90, bbox_inches="tight")  # type: ignore[attr-defined]
    plt.close(fig)  # type: ignore[arg-type]
    return buf.getvalue()


def _pyplot() -> Any:
    import matplotlib

    if "matplotlib.pyplot" not in sys.modules:
        matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def plot_curve(curve: BSplineCurve, *, ax: Any = None, title: str | None = None,
               hulls: bool = False, label: str = "curve", color: str = "black",
               polygon: bool = True, samples: int = 600) -> Any:
    """The curve, its control polygon and knots on a matplotlib axes, with a legend.

    A 3-D curve needs 3-D axes (``projection="3d"``) to be drawn in 3-D; on 2-D
    axes its (x, y) projection is drawn.  Without ``ax``, returns PNG bytes.

    Examples
    --------
    >>> import matplotlib
    >>> matplotlib.use("Agg")
    >>> import matplotlib.pyplot as plt
    >>> from splinecad import BSplineCurve, knots
    >>> c = BSplineCurve([[0, 0], [1, 2], [3, 2], [4, 0]], knots.clamped_uniform(4, 3), 3)
    >>> fig, ax = plt.subplots()
    >>> plot_curve(c, ax=ax) is ax, [t.get_text() for t in ax.get_legend().get_texts()]
    (True, ['curve', 'control polygon', 'knots'])
    >>> plt.close(fig)
    """
    plt = _pyplot()
    own = ax is None
    if own:
        fig, ax = plt.subplots(figsize=(5.0, 3.6))
    is3d = getattr(ax, "name", "") == "3d"
    a, b = curve.domain
    pts = curve(np.linspace(a, b, samples))
    ctrl = np.asarray(curve.control_points)
    distinct = np.unique(curve.knots)
    kx = curve(distinct[(distinct >= a) & (distinct <= b)])

    def xyz(p: np.ndarray) -> list[np.ndarray]:
        cols = [p[:, i] if i < p.shape[1] else np.zeros(len(p)) for i in range(3 if is3d else 2)]
        if p.shape[1] == 1:  # a 1-D curve: its coordinate against the parameter index
            cols = [np.arange(len(p), dtype=float), p[:, 0]] + ([np.zeros(len(p))] if is3d else [])
        return cols

    ax.plot(*xyz(pts), color=color, lw=2, label=label)
    if polygon:
        ax.plot(*xyz(ctrl), color="royalblue", lw=0.8, marker="o", ms=3.5,
                label="control polygon")
        if hulls and curve.dim == 2:
            from matplotlib.patches import Polygon

            p, k = curve.degree, curve.knots
            for j in range(p, curve.n_control):
                hull = _hull_faces(ctrl[j - p: j + 1]) if k[j] < k[j + 1] else None
                if hull is not None and hull[1].size > 3:
                    ring = hull[0][hull[1][1:]]
                    ax.add_patch(Polygon(ring, alpha=0.1, color="orange"))
        ax.plot(*xyz(kx), ls="none", marker="o", ms=5, color="red", label="knots")
    if not is3d:
        ax.set_aspect("equal", adjustable="datalim")
        ax.set_xlabel("x" if curve.dim > 1 else "control point index")
        ax.set_ylabel("y")
    else:
        ax.set_xlabel("x")
        ax.set_ylabel("y")
        ax.set_zlabel("z")
    ax.margins(0.04)
    if title:
        ax.set_title(title, fontsize=9)
    ax.legend(fontsize=7, loc="best")
    if own:
        fig.tight_layout()
        return _png(fig)
    return ax


def plot_basis(knots: ArrayLike, degree: int, *, title: str | None = None,
               ax: Any = None) -> Any:
    """The basis functions N_{i,p} on their domain, knots marked; PNG bytes (or ``ax``)."""
    plt = _pyplot()

    from . import basis
    from . import knots as _knots

    k = as_float_array(knots, "knots", ndim=1)
    p = as_degree(degree)
    n = k.size - p - 1
    if n < p + 1:
        raise KnotVectorError(
            f"knots: {k.size} knots give {n} basis functions of degree {p}; at least"
            f" degree + 1 = {p + 1} are needed ({2 * p + 2} knots)"
        )
    _knots.validate(k, p, n)
    a, b = k[p], k[n]
    u = np.linspace(a, b, 800)
    span = _knots.find_span(k, p, u)
    vals = basis.basis_functions(k, p, span, u)
    full = np.zeros((u.size, n))
    cols = span[:, None] - p + np.arange(p + 1)[None, :]
    np.put_along_axis(full, cols, vals, axis=1)
    own = ax is None
    if own:
        fig, ax = plt.subplots(figsize=(6.4, 2.8))
    lines = ax.plot(u, full, lw=1.2)
    for i, line in enumerate(lines[:8]):
        line.set_label(f"N{i},{p}")
    for j, x in enumerate(np.unique(k[(k >= a) & (k <= b)])):
        ax.axvline(x, color="0.8", lw=0.6, zorder=0, label="knots" if j == 0 else None)
    ax.set_xlabel("u")
    ax.set_ylabel("N_{i,p}(u)")
    ax.set_title(title or f"B-spline basis, degree {p}, {n} functions", fontsize=9)
    ax.legend(fontsize=6, ncol=3, loc="upper right")
    ax.margins(x=0.01)
    if own:
        return _png(fig)
    return ax


def plot_errors(labels: Sequence[str], figures: Sequence[Sequence[float]], tolerance: float,
                *, title: str = "measured figures", ax: Any = None,
                tolerances: Sequence[float | None] | None = None) -> Any:
    """Each label's measured figures (one dot per case) on a log scale, tolerance dashed.

    Exact zeros cannot sit on a log axis: they are drawn on their own row
    below the others, labeled "exact 0".  ``tolerances`` (one per label)
    draws each label's own tolerance when it differs from ``tolerance``.
    """
    plt = _pyplot()
    own = ax is None
    if own:
        fig, ax = plt.subplots(figsize=(7.5, 3.4))
    positive = [v for vals in figures for v in vals if v > 0 and np.isfinite(v)]
    low = min(positive + [tolerance]) if positive else tolerance
    zero_row = 10 ** (np.floor(np.log10(low)) - 1.5)
    any_zero = False
    for i, values in enumerate(figures):
        v = np.asarray(values, dtype=np.float64)
        if not v.size:
            continue
        x = i + np.linspace(-0.25, 0.25, v.size)
        nz = v > 0
        ax.scatter(x[nz], v[nz], s=8, alpha=0.6, color="C0",
                   label="measured (one dot per case)" if i == 0 or not any(
                       len(f) for f in figures[:i]) else None)
        if (~nz).any():
            any_zero = True
            ax.scatter(x[~nz], np.full(int((~nz).sum()), zero_row), s=8, marker="s",
                       color="0.45", label=None)
    ax.axhline(tolerance, color="red", ls="--", lw=1, label=f"tolerance {tolerance:g}")
    for i, t in enumerate(tolerances or []):
        if t is not None and t > 0 and t != tolerance:
            ax.hlines(t, i - 0.35, i + 0.35, color="red", lw=1.5)
    ax.set_yscale("log")
    if any_zero:
        ax.axhline(zero_row * 3, color="0.7", lw=0.6)
        ax.scatter([], [], s=8, marker="s", color="0.45", label="exactly 0")
        ticks = [t for t in ax.get_yticks() if t > zero_row * 3]
        ax.set_yticks([zero_row] + ticks)
        ax.set_yticklabels(["exact 0"] + [f"1e{int(round(np.log10(t)))}" for t in ticks])
        ax.set_ylim(zero_row / 3, max(positive + [tolerance]) * 30)
    ax.set_xticks(range(len(labels)))
    ax.set_xticklabels(labels, rotation=45, ha="right", fontsize=8)
    ax.set_xlim(-0.6, len(labels) - 0.4)
    ax.set_xlabel("check")
    ax.set_ylabel("relative figure")
    ax.set_title(title, fontsize=10)
    ax.legend(fontsize=7, loc="upper left")
    if own:
        return _png(fig)
    return ax


def plot_curvature_comb(curve: BSplineCurve, *, ax: Any = None, teeth: int = 200,
                        scale: float | None = None, title: str | None = None) -> Any:
    """The curvature comb: at each tooth, the curve point moved by ``-scale * kappa * N``.

    The teeth point away from the centre of curvature, with length proportional
    to the curvature (:meth:`~splinecad.BSplineCurve.curvature`, principal
    normal from :meth:`~splinecad.BSplineCurve.frame`); their tips are joined.
    2-D curves are drawn in the plane, 3-D ones on 3-D axes.  ``scale``
    defaults to 20% of the curve's size over the largest curvature.  Without
    ``ax``, returns PNG bytes.

    Examples
    --------
    >>> from splinecad import BSplineCurve, knots
    >>> c = BSplineCurve([[0, 0], [1, 2], [3, -1], [4, 1]], knots.clamped_uniform(4, 3), 3)
    >>> plot_curvature_comb(c)[:8] == b"\\x89PNG\\r\\n\\x1a\\n"
    True
    """
    from .errors import DimensionError
    from .errors import SplineError as _SplineError

    if curve.dim not in (2, 3):
        raise DimensionError(f"a curvature comb needs a 2-D or 3-D curve, got dim {curve.dim}")
    if isinstance(teeth, bool) or not isinstance(teeth, int) or teeth < 2:
        raise _SplineError(f"teeth must be an integer >= 2, got {teeth!r}")
    plt = _pyplot()
    own = ax is None
    is3d = curve.dim == 3
    if own:
        fig = plt.figure(figsize=(5.0, 3.6))
        ax = fig.add_subplot(111, projection="3d" if is3d else None)
    a, b = curve.domain
    u = np.linspace(a, b, teeth)
    pts = curve(u)
    kappa = curve.curvature(u)
    kappa = np.where(np.isfinite(kappa), kappa, 0.0)
    _, normal, _ = curve.frame(u)
    normal = normal[:, : curve.dim]
    if scale is None:
        top = float(kappa.max())
        scale = 0.2 * curve.size / top if top > 0 else 0.0
    tips = pts - float(scale) * kappa[:, None] * normal
    dense = curve(np.linspace(a, b, max(600, 3 * teeth)))
    ax.plot(*dense.T, color="black", lw=1.5, label="curve")
    for p, q in zip(pts, tips):
        ax.plot(*np.stack([p, q]).T, color="tab:orange", lw=0.6)
    ax.plot(*tips.T, color="tab:red", lw=0.9, label="curvature comb")
    if not is3d:
        ax.set_aspect("equal", adjustable="datalim")
    if title:
        ax.set_title(title, fontsize=9)
    ax.legend(fontsize=7, loc="best")
    if own:
        return _png(fig)
    return ax
