"""The records and problems of :func:`splinecad.step_read.read_step`."""

from __future__ import annotations

from dataclasses import dataclass

from .occ import EdgeCurve

__all__ = ["StepProblem", "StepCurve"]


@dataclass(frozen=True)
class StepProblem:
    """One problem of a STEP file.

    Attributes
    ----------
    file : str
    entity : int or None
        The STEP entity ``#id`` (None for the file's structure).
    kind : str
        "syntax", "value" (not a finite number), "reference", "bspline" (a curve
        OCCT would refuse), "transfer" (a curve that did not come through),
        "occt" (a failure OCCT's parser reported), "structure", "crash", or "affected"
        (a curve that came through, or did not, next to a malformed entity: on a face OCCT
        healed, in a face boundary with a malformed segment; its range may be OCCT's).
    reason : str
    line : int or None
    """

    file: str
    entity: int | None
    kind: str
    reason: str
    line: int | None = None

    def __str__(self) -> str:
        where = "" if self.entity is None else f"#{self.entity}"
        if self.line is not None:
            where = f"{where} (line {self.line})".lstrip()
        return f"{self.file}: {where + ': ' if where else ''}{self.kind}: {self.reason}"


@dataclass(frozen=True)
class StepCurve(EdgeCurve):
    """An :class:`~splinecad.occ.EdgeCurve` with what the STEP file says about it.

    Attributes
    ----------
    entity : int or None
        The ``#id`` of the B-spline curve entity (None when OCCT made the curve,
        e.g. from a pcurve, or it could not be matched).
    edge_entity : int or None
        The ``#id`` of the ``EDGE_CURVE`` of ``edge``.
    same_sense : bool or None
        The ``EDGE_CURVE``'s ``same_sense`` flag (False: the edge runs against the
        curve).
    solid, product : str or None
        ``"#id TYPE 'name'"`` of the solid (or shell, curve set) holding the edge and
        of its product, where the file says.
    file : str
    via : str or None
        The entities between the curve entity and the shape when they are not just an
        ``EDGE_CURVE``: ``"#136 SURFACE_CURVE < #137 COMPOSITE_CURVE_SEGMENT < ..."`` for a
        face boundary, ``"#12 PCURVE"`` when OCCT built the 3-D curve from a pcurve (then
        ``entity`` is the pcurve's 2-D curve); for a curve OCCT made (``made_from``), how.
    made_from : int or None
        For a curve that is not a B-spline curve entity of the file: the ``#id`` of the
        entity OCCT made it from -- the line or circle a ``convert=True`` record was
        converted from, or the face whose boundary OCCT's healing completed (a seam it
        added on a closed surface: ``via`` says which).  Every record has ``entity`` or
        ``made_from`` where the file has topology OCCT's transfer keeps track of.
    reversed : bool
        For an edge with an ``EDGE_CURVE``: ``not same_sense`` (the edge runs against its
        curve; ``edge`` is oriented so), whatever face OCCT's shape lists it in first.
    """

    entity: int | None = None
    edge_entity: int | None = None
    same_sense: bool | None = None
    solid: str | None = None
    product: str | None = None
    file: str = ""
    via: str | None = None
    made_from: int | None = None


