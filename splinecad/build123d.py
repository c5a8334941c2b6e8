"""build123d plugin: splinecad curves as build123d edges, in builders and algebra mode, and back.

* :func:`to_b3d_edge` gives a ``build123d.Edge`` (algebra mode: combine it
  with ``+``, put it in ``Wire``, ``sweep``, ...).
* :class:`BSplineLine` is a line object for ``BuildLine`` contexts, like
  ``Spline`` but with the curve's exact poles, knots and weights.
* :func:`from_build123d` and :func:`build123d_curves` bring curves back.

Examples
--------
>>> import build123d as bd
>>> from splinecad import BSplineCurve
>>> from splinecad.build123d import BSplineLine, from_build123d
>>> c = BSplineCurve.closed([[10, 0], [0, 10], [-10, 0], [0, -10]], 3)
>>> with bd.BuildPart() as part:
...     with bd.BuildSketch():
...         with bd.BuildLine():
...             _ = BSplineLine(c)
...         _ = bd.make_face()
...     _ = bd.extrude(amount=2)
>>> part.part.volume > 0
True
>>> from_build123d(part.edges().sort_by(bd.Axis.Z)[0], dim=2) == c
True
"""

from __future__ import annotations

from typing import Any

import build123d as bd

from . import occ
from .bspline import BSplineCurve
from .errors import InputTypeError, OCCTError
from .occ import EdgeCurve

__all__ = ["to_b3d_edge", "BSplineLine", "from_build123d", "build123d_curves"]


def to_b3d_edge(curve: BSplineCurve, first: float | None = None,
                last: float | None = None) -> bd.Edge:
    """A ``build123d.Edge`` on the curve (its domain, or ``[first, last]``), bit for bit.

    2-D curves lie in z = 0.
    """
    return bd.Edge(occ.to_edge(curve, first, last))


class BSplineLine(bd.BaseLineObject):  # type: ignore[misc]
    """A splinecad curve as a line object in a ``BuildLine`` context.

    Parameters
    ----------
    curve : BSplineCurve
        Global coordinates (2-D curves in z = 0), like build123d's ``Spline``.
    mode : build123d.Mode
    """

    _applies_to = ["BuildLine"]

    def __init__(self, curve: BSplineCurve, mode: bd.Mode = bd.Mode.ADD) -> None:
        super().__init__(bd.Wire([to_b3d_edge(curve)]), mode=mode)


def _shape(obj: Any) -> Any:
    wrapped = getattr(obj, "wrapped", None)
    if wrapped is None:
        raise InputTypeError(f"expected a build123d shape, got {type(obj).__name__}")
    return wrapped


def build123d_curves(shape: Any, *, convert: bool = False) -> list[EdgeCurve]:
    """Every B-spline edge of a build123d shape (see :func:`splinecad.occ.bspline_edges`)."""
    return occ.bspline_edges(_shape(shape), convert=convert)


def from_build123d(edge_or_shape: Any, *, dim: int | None = None) -> BSplineCurve:
    """The splinecad curve of a build123d B-spline edge (or of a shape with exactly one)."""
    recs = occ.bspline_edges(_shape(edge_or_shape))
    if len(recs) != 1:
        raise OCCTError(
            f"from_build123d needs exactly one B-spline edge, found {len(recs)};"
            " use build123d_curves() for all of them"
        )
    return occ.from_occ(recs[0].edge, dim=dim)
