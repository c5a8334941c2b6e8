"""cadquery plugin: splinecad curves as cadquery edges and wires, in Workplane chains, and back.

Importing this module registers :func:`bspline` as the ``Workplane.bspline``
method (cadquery's plugin convention), so a curve joins a chain like
``Workplane.spline`` does, but with its exact poles, knots and weights instead
of a re-interpolation.  The curve's coordinates are local to the workplane.

Examples
--------
>>> import cadquery as cq
>>> from splinecad import BSplineCurve
>>> import splinecad.cadquery as scq
>>> c = BSplineCurve.closed([[10, 0], [0, 10], [-10, 0], [0, -10]], 3)
>>> solid = cq.Workplane("XY").bspline(c).close().extrude(2)
>>> round(solid.val().Volume(), 6) > 0
True
>>> scq.from_cadquery(scq.to_cq_edge(c), dim=2) == c
True
"""

from __future__ import annotations

from typing import Any, TypeVar

import cadquery as cq

from . import occ
from .bspline import BSplineCurve
from .errors import InputTypeError, OCCTError
from .occ import EdgeCurve

__all__ = ["to_cq_edge", "to_cq_wire", "bspline", "from_cadquery", "cadquery_curves",
           "register"]

T = TypeVar("T", bound=cq.Workplane)


def to_cq_edge(curve: BSplineCurve, first: float | None = None,
               last: float | None = None) -> cq.Edge:
    """A ``cq.Edge`` on the curve (its domain, or ``[first, last]``), bit for bit.

    2-D curves lie in z = 0.
    """
    return cq.Edge(occ.to_edge(curve, first, last))


def to_cq_wire(curve: BSplineCurve) -> cq.Wire:
    """A one-edge ``cq.Wire`` on the curve (closed when the curve is)."""
    return cq.Wire.assembleEdges([to_cq_edge(curve)])


def bspline(self: T, curve: BSplineCurve, forConstruction: bool = False,  # noqa: N803
            makeWire: bool = False) -> T:  # noqa: N803
    """``Workplane.bspline(curve)``: add a splinecad curve to the chain as an edge.

    Parameters
    ----------
    curve : BSplineCurve
        In the workplane's local coordinates (2-D curves in its plane).
    forConstruction : bool
        As in ``Workplane.spline``: do not add it to the pending edges.
    makeWire : bool
        Add a wire instead of an edge (for sweeps and lofts).
    """
    edge = to_cq_edge(curve)
    plane = self.plane
    if not (plane.origin.toTuple() == (0.0, 0.0, 0.0) and plane.zDir.toTuple() == (0, 0, 1)
            and plane.xDir.toTuple() == (1, 0, 0)):
        edge = edge.transformShape(plane.rG)  # type: ignore[assignment]
    if makeWire:
        wire = cq.Wire.assembleEdges([edge])
        if not forConstruction:
            self._addPendingWire(wire)
        return self.newObject([wire])
    if not forConstruction:
        self._addPendingEdge(edge)
    return self.newObject([edge])


def register() -> None:
    """Make ``cq.Workplane.bspline`` available (done on import)."""
    cq.Workplane.bspline = bspline  # type: ignore[attr-defined]


def _shape(obj: Any) -> Any:
    if isinstance(obj, cq.Workplane):
        vals = obj.vals()
        if len(vals) != 1:
            raise InputTypeError(
                f"the Workplane holds {len(vals)} objects; pass one edge or shape"
            )
        obj = vals[0]
    if isinstance(obj, cq.Shape):
        return obj.wrapped
    raise InputTypeError(
        f"expected a cadquery Shape or Workplane, got {type(obj).__name__}"
    )


def cadquery_curves(shape: Any, *, convert: bool = False) -> list[EdgeCurve]:
    """Every B-spline edge of a cadquery shape or Workplane (see :func:`occ.bspline_edges`)."""
    return occ.bspline_edges(_shape(shape), convert=convert)


def from_cadquery(edge_or_shape: Any, *, dim: int | None = None) -> BSplineCurve:
    """The splinecad curve of a cadquery B-spline edge (or of a shape with exactly one).

    Use :func:`cadquery_curves` for shapes with several edges.
    """
    recs = occ.bspline_edges(_shape(edge_or_shape))
    if len(recs) != 1:
        raise OCCTError(
            f"from_cadquery needs exactly one B-spline edge, found {len(recs)};"
            " use cadquery_curves() for all of them"
        )
    return occ.from_occ(recs[0].edge, dim=dim)


register()
