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


def test_render_curve_far_from_one_does_not_crash_vtk() -> None:
    # coordinates ~1e299 (a valid quartic) killed the process inside VTK (SIGSEGV); the
    # render is of a centred, scaled copy.  Each run in a child process.
    code = (
        "import sys, numpy as np\n"
        "from splinecad import BSplineCurve, knots\n"
        "from splinecad.plot import render_curve\n"
        "P = np.array([[0.0, -2.2e299, -4.0e299], [5.4e297, 4.1e299, 7.7e299],"
        " [-1.8e299, 0.0, -4.8e299], [-2.8e299, 0.0, 9.8e299], [0.0, 2.8e299, 0.0]])"
        " * float(sys.argv[1])\n"
        "c = BSplineCurve(P, knots.clamped_uniform(5, 4), 4)\n"
        "png = render_curve(c, window_size=(120, 90))\n"
        "print(png[:4] == b'\\x89PNG')\n"
    )
    for s in ("1", "1e-200", "1e-598"):
        res = subprocess.run([sys.executable, "-c", code, s], capture_output=True, text=True,
                             timeout=300)
        assert res.returncode == 0, (s, res.returncode, res.stderr[-500:])
        assert res.stdout.strip() == "True"
