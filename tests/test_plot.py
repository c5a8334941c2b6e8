"""splinecad.plot: off-screen renders and matplotlib plots come out as PNG images."""

from __future__ import annotations

import io
import subprocess
import sys

import numpy as np
import pytest

from splinecad import BSplineCurve, knots
from splinecad.plot import plot_basis, plot_errors, render_curve

PNG = b"\x89PNG\r\n\x1a\n"


def _size(png: bytes) -> tuple[int, int]:
    from PIL import Image

    with Image.open(io.BytesIO(png)) as im:
        return im.size


@pytest.mark.parametrize("curve", [
    BSplineCurve([[0, 0], [1, 2], [3, 2], [4, 0], [5, 1]], knots.clamped_uniform(5, 3), 3),
    BSplineCurve(np.random.default_rng(0).normal(size=(7, 3)), knots.uniform(7, 2), 2,
                 weights=np.linspace(0.5, 2, 7)),
    BSplineCurve.closed([[1, 0, 0], [0, 1, 0.5], [-1, 0, 0], [0, -1, -0.5]], 2),
    # degenerate hulls: collinear and coincident control points
    BSplineCurve([[0, 0], [1, 1], [2, 2], [2, 2], [3, 3]], knots.clamped_uniform(5, 2), 2),
], ids=["2d", "3d-rational", "closed", "degenerate"])
def test_render_curve(curve: BSplineCurve) -> None:
    png = render_curve(curve, window_size=(160, 120), title="t")
    assert png.startswith(PNG) and _size(png) == (160, 120)


def test_plot_basis_and_errors() -> None:
    png = plot_basis([0, 0, 0, 0, 0.3, 0.3, 0.7, 1, 1, 1, 1], 3)
    assert png.startswith(PNG)
    png = plot_errors(["a", "b"], [[1e-16, 3e-15], [0.0, 1e-13]], 1e-12)
    assert png.startswith(PNG)


def test_import_is_light() -> None:
    code = ("import sys, splinecad.plot; "
            "bad = [m for m in ('pyvista', 'matplotlib', 'vtk', 'OCP') if m in sys.modules]; "
            "sys.exit(bool(bad))")
    assert subprocess.run([sys.executable, "-c", code], check=False).returncode == 0


def test_render_is_scale_free_and_survives_the_ends_of_the_float_range() -> None:
    # VTK crashed (SIGSEGV) on a quartic with coordinates about 1e299 (issue 10); the render
    # now draws the curve moved to the origin and scaled by a power of two, so a curve
    # scaled by 2^k gives the same picture; the huge one runs in a child process
    c = BSplineCurve(np.random.default_rng(1).uniform(-1, 1, (5, 3)), knots.clamped_uniform(5, 4),
                     4)
    tiny = c.transformed(np.eye(3) * 2.0 ** -900)
    assert render_curve(tiny, window_size=(120, 90)) == render_curve(c, window_size=(120, 90))
    code = ("import numpy as np, sys\n"
            "from splinecad import BSplineCurve, knots\n"
            "from splinecad.plot import render_curve\n"
            "P = np.array([[0.0, -2.2e299, -4.0e299], [5.4e297, 4.1e299, 7.7e299],"
            " [-1.8e299, 0.0, -4.8e299], [-2.8e299, 0.0, 9.8e299], [0.0, 2.8e299, 0.0]])\n"
            "png = render_curve(BSplineCurve(P, knots.clamped_uniform(5, 4), 4),"
            " window_size=(120, 90))\n"
            "sys.stdout.buffer.write(png[:8])\n")
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, check=False)
    assert res.returncode == 0, res.stderr.decode()[-500:]
    assert res.stdout == PNG


@pytest.mark.parametrize(("call", "error"), [
    (lambda: plot_basis([2, 2, 2, 1, 0, 0, 0], 2), "KnotVectorError"),
    (lambda: plot_basis([0, 0, 0, 1, 2, 2, 2], 2.5), "DegreeError"),
    (lambda: plot_basis([0, 0, 1, 1], 2), "KnotVectorError"),
    (lambda: plot_basis([0, 0, 0, np.nan, 2, 2, 2], 2), "NonFiniteError"),
    (lambda: plot_basis("abc", 2), "InputTypeError"),
    (lambda: render_curve("x"), "SplineError"),
])
def test_plot_bad_input_raises_spline_errors(call, error: str) -> None:
    from splinecad import errors

    with pytest.raises(getattr(errors, error)):
        call()


def _axes(projection: str | None = None):  # type: ignore[no-untyped-def]
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig = plt.figure()
    return fig, fig.add_subplot(1, 1, 1, projection=projection)


def _legend(ax) -> list[str]:  # type: ignore[no-untyped-def]
    leg = ax.get_legend()
    assert leg is not None, "no legend"
    return [t.get_text() for t in leg.get_texts()]


def test_curves_draw_on_a_given_ax_with_a_legend() -> None:
    import matplotlib.pyplot as plt

    from splinecad.plot import plot_curve

    c2 = BSplineCurve([[0, 0], [1, 2], [3, 2], [4, 0], [5, 1]], knots.clamped_uniform(5, 3), 3)
    fig, ax = _axes()
    assert render_curve(c2, ax=ax) is ax  # matplotlib instead of pyvista
    assert _legend(ax) == ["curve", "control polygon", "knots"]
    assert ax.get_xlabel() == "x" and ax.get_ylabel() == "y"
    x0, x1 = ax.get_xlim()
    assert x0 < 0 and x1 > 5 and (x1 - x0) < 5 * 1.5  # tight framing around the polygon
    plt.close(fig)
    c3 = BSplineCurve(np.random.default_rng(0).normal(size=(7, 3)), knots.uniform(7, 2), 2)
    fig, ax = _axes("3d")
    assert plot_curve(c3, ax=ax, label="mine") is ax
    assert _legend(ax)[0] == "mine" and ax.get_zlabel() == "z"
    plt.close(fig)


def test_basis_and_errors_draw_on_a_given_ax() -> None:
    import matplotlib.pyplot as plt

    fig, ax = _axes()
    assert plot_basis([0, 0, 0, 0, 0.5, 1, 1, 1, 1], 3, ax=ax) is ax
    assert "knots" in _legend(ax) and ax.get_xlabel() == "u"
    plt.close(fig)
    fig, ax = _axes()
    assert plot_errors(["a", "b"], [[1e-16, 0.0], [3e-15]], 1e-12, ax=ax) is ax
    labels = _legend(ax)
    assert "tolerance 1e-12" in labels and "exactly 0" in labels
    ticks = [t.get_text() for t in ax.get_yticklabels()]
    assert ticks[0] == "exact 0"  # zeros on their own labeled row, not pinned at 1e-18
    assert ax.get_xlabel() == "check" and ax.get_ylabel() == "relative figure"
    plt.close(fig)


def test_pyvista_render_has_a_legend_and_a_tight_camera() -> None:
    from PIL import Image

    c = BSplineCurve([[0, 0], [10, 20], [30, 20], [40, 0]], knots.clamped_uniform(4, 3), 3)
    png = render_curve(c, window_size=(320, 240), hulls=False)
    with Image.open(io.BytesIO(png)) as im:
        rgb = np.asarray(im.convert("RGB"), dtype=float)
    dark = (rgb.sum(axis=-1) < 200)  # the black curve and the legend text
    rows, cols = np.nonzero(dark)
    assert cols.max() - cols.min() > 0.6 * 320  # the curve fills the frame
