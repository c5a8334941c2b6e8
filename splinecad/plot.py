"""Pictures of curves: pyvista off-screen renders and matplotlib plots, as PNG bytes.

- :func:`render_curve`: the curve, its control polygon, its knots (points on
  the curve) and the convex hull of each segment's control points, rendered
  off-screen with pyvista (no display needed);
- :func:`plot_basis`: the basis functions N_{i,p} of a knot vector (matplotlib);
- :func:`plot_errors`: measured figures against their tolerance, log scale.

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
from collections.abc import Sequence

import numpy as np
from numpy.typing import ArrayLike

from .bspline import BSplineCurve

__all__ = ["render_curve", "plot_basis", "plot_errors"]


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
                 hulls: bool = True, title: str | None = None) -> bytes:
    """An off-screen pyvista render of a 2D or 3D curve as PNG bytes.

    The curve is drawn in black, the control polygon in blue with its points,
    the knots as red points on the curve and each segment's convex hull
    (of its degree + 1 control points) as a translucent surface.

    Examples
    --------
    >>> from splinecad import BSplineCurve, knots
    >>> c = BSplineCurve([[0, 0], [1, 2], [3, 2], [4, 0]], knots.clamped_uniform(4, 3), 3)
    >>> render_curve(c, window_size=(200, 150))[:4] == b"\\x89PNG"
    True
    """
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

    a, b = curve.domain
    u = np.linspace(a, b, 600)
    pts = pad(curve(u))
    ctrl = pad(curve.control_points)
    distinct = np.unique(curve.knots)
    distinct = distinct[(distinct >= a) & (distinct <= b)]
    knots_xyz = pad(curve(distinct))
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
    if curve.dim < 3:
        plotter.view_xy()  # type: ignore[call-arg]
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


def plot_basis(knots: ArrayLike, degree: int, *, title: str | None = None) -> bytes:
    """The basis functions N_{i,p} on their domain, knots marked; PNG bytes."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from . import basis
    from . import knots as _knots

    k = np.asarray(knots, dtype=np.float64)
    p = int(degree)
    n = k.size - p - 1
    a, b = k[p], k[n]
    u = np.linspace(a, b, 800)
    span = _knots.find_span(k, p, u)
    vals = basis.basis_functions(k, p, span, u)
    full = np.zeros((u.size, n))
    cols = span[:, None] - p + np.arange(p + 1)[None, :]
    np.put_along_axis(full, cols, vals, axis=1)
    fig, ax = plt.subplots(figsize=(6.4, 2.8))
    ax.plot(u, full, lw=1.2)
    for x in np.unique(k[(k >= a) & (k <= b)]):
        ax.axvline(x, color="0.8", lw=0.6, zorder=0)
    ax.set_xlabel("u")
    ax.set_ylabel("N_{i,p}(u)")
    ax.set_title(title or f"B-spline basis, degree {p}, {n} functions")
    return _png(fig)


def plot_errors(labels: Sequence[str], figures: Sequence[Sequence[float]], tolerance: float,
                *, title: str = "measured figures") -> bytes:
    """Each label's measured figures (one dot per case) on a log scale, tolerance dashed."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7.5, 3.2))
    floor = 1e-18
    for i, values in enumerate(figures):
        v = np.maximum(np.asarray(values, dtype=np.float64), floor)
        if v.size:
            x = i + np.linspace(-0.25, 0.25, v.size)
            ax.scatter(x, v, s=8, alpha=0.6)
    ax.axhline(tolerance, color="red", ls="--", lw=1, label=f"tolerance {tolerance:g}")
    ax.set_yscale("log")
    ax.set_xticks(range(len(labels)))
    ax.set_xticklabels(labels, rotation=45, ha="right", fontsize=8)
    ax.set_ylabel("relative figure")
    ax.set_title(title)
    ax.legend(fontsize=8)
    return _png(fig)
