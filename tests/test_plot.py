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
