"""Matching what OpenCASCADE's STEP reader made with the entities of the file.

- :func:`occt_ids`: the entity ``#id`` of each entity of OCCT's model (its order is the
  file's; after a syntax error OCCT's parser resynchronizes on the next ``#n =``, so the two
  are aligned by type);
- :func:`face_edges` and :class:`FaceFinder`: the faces an edge of OCCT's shape bounds, for
  the edges OCCT's healing made (a seam it adds to a face on a closed surface) or rebuilt
  (an edge it split), which no entity of the file maps to;
- :func:`entity_curves`, :func:`scan_curves`, :func:`match`, :func:`match_loose`: the B-spline
  curve entity of a curve by its data (knots, weights, poles up to the file's unit).
"""

from __future__ import annotations

import math
import re
from typing import Any

import numpy as np

from .bspline import BSplineCurve
from .errors import SplineError
from .occ import EdgeCurve
from .step_graph import walk_down
from .step_syntax import StepModel, bspline_data

__all__ = ["occt_ids", "face_edges", "FaceFinder", "entity_curves", "scan_curves", "match",
           "match_loose", "FACES"]


def occt_ids(model: StepModel, omodel: Any) -> list[int]:
    """The entity id of each of OCCT's model entities (in its order: the file's), or [] when
    OCCT's model does not line up with the scan.  OCCT keeps a statement the scan could not
    parse (as an entity with failures): with such statements the ids are those of every
    statement in the file's order, checked on the ``EDGE_CURVE`` positions."""
    n = omodel.NbEntities()
    ids = list(model.entities)
    if n == len(ids) and not model.broken:
        return ids
    full = sorted([*model.entities, *model.broken],
                  key=lambda i: model.entities[i].start if i in model.entities
                  else model.broken[i][0])
    for cand in (full, ids):
        if len(cand) == n and _lines_up(model, omodel, cand):
            return cand
    # OCCT's parser resynchronizes on the next "#n =" after a syntax error: align its
    # entities with the file's labels by type (-1 where they do not line up)
    return _aligned(model, omodel)


_LABEL = re.compile(r"(?m)^\s*#(\d+)\s*=")


def _norm(name: str) -> str:
    return name.replace("_", "").upper()


def _aligned(model: StepModel, omodel: Any, window: int = 400, run: int = 4) -> list[int]:
    """Each of OCCT's entities matched to a label of the file by a greedy alignment of the
    two type sequences (re-synchronized on ``run`` equal types within ``window``)."""
    text = model.text
    data = text.upper().find("DATA;")
    labels = [int(x) for x in _LABEL.findall(text, max(data, 0))]

    def kind(eid: int) -> str:
        e = model.entities.get(eid)
        return "?" if e is None or e.complex else _norm(e.types[0])

    a = [kind(x) for x in labels]
    b = []
    for i in range(1, omodel.NbEntities() + 1):
        t = omodel.Value(i).DynamicType().Name()
        t = t.split("_", 1)[-1]
        b.append("?" if "And" in t or t == "UndefinedEntity" else _norm(t))
    out = [-1] * len(b)
    i = j = 0
    while i < len(a) and j < len(b):
        if a[i] == b[j] or "?" in (a[i], b[j]):
            if a[i] == b[j]:
                out[j] = labels[i]
            i += 1
            j += 1
            continue
        step = None
        for s in range(1, window):
            for di in range(s + 1):
                dj = s - di
                if i + di + run <= len(a) and j + dj + run <= len(b) \
                        and a[i + di:i + di + run] == b[j + dj:j + dj + run]:
                    step = (di, dj)
                    break
            if step:
                break
        if step is None:
            break
        i, j = i + step[0], j + step[1]
    return out


def _lines_up(model: StepModel, omodel: Any, ids: list[int]) -> bool:
    from OCP.StepShape import StepShape_EdgeCurve

    for i, eid in enumerate(ids, start=1):
        e = model.entities.get(eid)
        if e is not None and "EDGE_CURVE" in e.parts and not e.complex \
                and not isinstance(omodel.Value(i), StepShape_EdgeCurve):
            return False
    return True


FACES = ("ADVANCED_FACE", "FACE_SURFACE")


def face_edges(model: StepModel, face: int) -> set[int]:
    """The EDGE_CURVE ids of a face's loops."""
    seen = walk_down(model, model.entities[face].refs,
                     lambda e: any(t in e.parts for t in _LOOPS))
    return {r for r in seen if r in model.entities and "EDGE_CURVE" in model.entities[r].parts}


_LOOPS = ("FACE_BOUND", "FACE_OUTER_BOUND", "EDGE_LOOP", "ORIENTED_EDGE")


class FaceFinder:
    """The faces (entity ids) an edge of OCCT's shape bounds, and the ``EDGE_CURVE``s of the
    file in their loops: for the edges OCCT's healing made (a seam it added to a face on a
    closed surface) or rebuilt (an edge it split), which no entity of the file maps to."""

    def __init__(self, model: StepModel, omodel: Any, ids: list[int], tr: Any,
                 shape: Any) -> None:
        self.model, self.tr, self.shape = model, tr, shape
        self.omodel, self.ids = omodel, ids
        self._index: dict[Any, int] | None = None
        self._ancestors: Any = None

    def _faces_of(self, edge: Any) -> list[tuple[int, bool]]:
        from OCP.BRep import BRep_Tool
        from OCP.TopAbs import TopAbs_EDGE, TopAbs_FACE
        from OCP.TopExp import TopExp
        from OCP.TopLoc import TopLoc_Location
        from OCP.TopoDS import TopoDS
        from OCP.TopTools import TopTools_IndexedDataMapOfShapeListOfShape

        if self._index is None:
            self._index = {self.omodel.Value(i): eid for i, eid in enumerate(self.ids, start=1)
                           if eid in self.model.entities
                           and any(t in self.model.entities[eid].parts for t in FACES)}
            self._ancestors = TopTools_IndexedDataMapOfShapeListOfShape()
            TopExp.MapShapesAndAncestors_s(self.shape, TopAbs_EDGE, TopAbs_FACE,
                                           self._ancestors)
        if edge is None or not self._ancestors.Contains(edge):
            return []
        out: list[tuple[int, bool]] = []
        for f in self._ancestors.FindFromKey(edge):
            face = TopoDS.Face_s(f)
            ent = self.tr.EntityFromShapeResult(face, 1)
            if ent is None:
                ent = self.tr.EntityFromShapeResult(face.Located(TopLoc_Location()), 1)
            fid = self._index.get(ent) if ent is not None else None
            if fid is not None and all(fid != g for g, _ in out):
                out.append((fid, bool(BRep_Tool.IsClosed_s(TopoDS.Edge_s(edge), face))))
        return out

    def edges_in(self, face: int) -> set[int]:
        return face_edges(self.model, face)

    def missing(self) -> list[int]:
        """The face entities of the file that gave no face of OCCT's shape."""
        from OCP.TopAbs import TopAbs_FACE
        from OCP.TopExp import TopExp
        from OCP.TopLoc import TopLoc_Location
        from OCP.TopTools import TopTools_IndexedMapOfShape

        self._faces_of(None)
        fmap = TopTools_IndexedMapOfShape()
        TopExp.MapShapes_s(self.shape, TopAbs_FACE, fmap)
        assert self._index is not None
        have = set()
        for i in range(1, fmap.Extent() + 1):
            f = fmap.FindKey(i)
            ent = self.tr.EntityFromShapeResult(f, 1)
            if ent is None:
                ent = self.tr.EntityFromShapeResult(f.Located(TopLoc_Location()), 1)
            if ent is not None and ent in self._index:
                have.add(self._index[ent])
        return sorted(set(self._index.values()) - have)

    def account(self, rec: EdgeCurve, eid: int | None, edges: dict[int, Any]
                ) -> tuple[int | None, int | None, str | None]:
        """(the EDGE_CURVE it was rebuilt from, the face it was made on, a note)."""
        found = self._faces_of(rec.edge) if rec.edge is not None else []
        if not found:
            return None, None, None
        fid, seam = next(((f, s) for f, s in found if s), found[0])
        face = self.model.entities[fid]
        if eid is not None:
            cands = set.intersection(*(self.edges_in(f) for f, _ in found))
            cands = {e for e in cands if e in edges and edges[e].curve == eid}
            if len(cands) == 1:
                (e,) = cands
                return e, None, (f"rebuilt by OpenCASCADE's healing from EDGE_CURVE #{e}"
                                 f" (its range is OCCT's: the edge was split or trimmed)")
            return None, None, None
        surf = next((r for r in face.refs if r in self.model.entities
                     and not any(t in self.model.entities[r].parts
                                 for t in ("FACE_BOUND", "FACE_OUTER_BOUND"))), None)
        on = f" on #{surf} {self.model.entities[surf].types[0]}" if surf is not None else ""
        what = "a seam" if seam else "an edge"
        return None, fid, (f"{what} OpenCASCADE's healing added to #{fid} {face.types[0]}{on}"
                           " (no entity of the file)")


_CurveKey = tuple[int, bytes, bytes, int, bool]


def _curve_key(c: BSplineCurve) -> _CurveKey:
    w = b"" if c.weights is None else np.asarray(c.weights).tobytes()
    return (c.degree, np.asarray(c.knots).tobytes(), w, c.n_control, c.is_periodic)


def entity_curves(omodel: Any, ids: list[int], model: StepModel
                   ) -> dict[_CurveKey, list[tuple[int, np.ndarray]]]:
    """What OCCT makes of each good 3-D B-spline curve entity, by knots and weights
    (``StepToGeom::MakeBSplineCurve`` crashes on 2-D ones: only 3-D entities go in)."""
    from OCP.StepGeom import (
        StepGeom_BSplineCurveWithKnots,
        StepGeom_BSplineCurveWithKnotsAndRationalBSplineCurve,
    )
    from OCP.StepToGeom import StepToGeom

    from .occ import _from_geom

    out: dict[_CurveKey, list[tuple[int, np.ndarray]]] = {}
    for i, eid in enumerate(ids, start=1):
        e = model.entities.get(eid)  # (a bad entity is a placeholder in this model)
        if e is None or not e.is_bspline_curve():
            continue
        try:
            if bspline_data(model, e).dim != 3:
                continue
        except ValueError:
            continue
        ent = omodel.Value(i)
        if not isinstance(ent, (StepGeom_BSplineCurveWithKnots,
                                StepGeom_BSplineCurveWithKnotsAndRationalBSplineCurve)):
            continue  # (it crashes on the other subtypes)
        try:
            geom = StepToGeom.MakeBSplineCurve_s(ent)
            if geom is None:
                continue
            c = _from_geom(geom, None)
        except (SplineError, RuntimeError, ValueError, TypeError):
            continue
        out.setdefault(_curve_key(c), []).append((eid, np.asarray(c.control_points)))
    return out


_LooseKey = tuple[int, int, bool]


def scan_curves(model: StepModel, bad: dict[int, str]
                 ) -> dict[_LooseKey, list[tuple[int, np.ndarray, np.ndarray | None]]]:
    """Every good 3-D B-spline curve entity of the scan, whatever its subtype (uniform,
    quasi-uniform and Bezier curves have implied knots, which OCCT fills in its own way):
    (degree, poles, rational) -> [(id, poles, weights)]."""
    out: dict[_LooseKey, list[tuple[int, np.ndarray, np.ndarray | None]]] = {}
    for e in model.entities.values():
        if e.id in bad or not e.is_bspline_curve():
            continue
        try:
            d = bspline_data(model, e)
        except ValueError:
            continue
        if d.dim != 3:
            continue
        w = None if d.weights is None else np.asarray(d.weights, dtype=float)
        out.setdefault((d.degree, len(d.poles), w is not None), []).append(
            (e.id, np.asarray(d.poles, dtype=float), w))
    return out


def match_loose(c: BSplineCurve, loose: dict[_LooseKey, list[tuple[int, np.ndarray,
                                                                     np.ndarray | None]]]
                 ) -> list[int]:
    """The entities whose poles (and weights) are those of ``c``, exactly or up to one scale
    factor (the file's length unit): for the subtypes :func:`entity_curves` leaves out."""
    cands = loose.get((c.degree, c.n_control, c.weights is not None))
    if not cands:
        return []
    pts = np.asarray(c.control_points)
    w = None if c.weights is None else np.asarray(c.weights)
    ok = [eid for eid, q, qw in cands
          if (w is None or (qw is not None and np.allclose(qw / qw[0], w / w[0], rtol=1e-14,
                                                          atol=0)))
          and np.array_equal(q, pts)]
    if ok:
        return ok
    found = []
    for eid, q, qw in cands:
        if w is not None and (qw is None or not np.allclose(qw / qw[0], w / w[0], rtol=1e-14,
                                                            atol=0)):
            continue
        if _same_up_to_scale(q, pts):
            found.append(eid)
    return found


def _same_up_to_scale(q: np.ndarray, pts: np.ndarray) -> bool:
    """``pts`` is ``q`` times one factor (the file's length unit), to rounding."""
    top, qt = float(np.abs(pts).max()), float(np.abs(q).max())
    if qt == 0.0 or top == 0.0:
        return bool(qt == top)
    if abs(top / qt - 1.0) < 1e-9:
        return False  # (no unit to convert: OCCT copies the values bit for bit; a curve only
        # that close is another one, e.g. one OCCT's healing made next to it)
    return bool(np.allclose(q * (top / qt), pts, rtol=0, atol=1e-12 * top))


def _shape_of(pts: np.ndarray) -> np.ndarray:
    d = np.linalg.norm(pts - pts[0], axis=-1)
    top = float(d.max())
    return d / top if top > 0 else d


def match(c: BSplineCurve, keys: dict[_CurveKey, list[tuple[int, np.ndarray]]]
           ) -> list[int]:
    """The entities whose OCCT curve is ``c`` (up to the file's unit and placement): the
    first is the record's; several when the file holds the same curve more than once."""
    cands = keys.get(_curve_key(c))
    if not cands:
        return []
    pts = np.asarray(c.control_points)
    exact = [eid for eid, q in cands if q.shape == pts.shape and np.array_equal(q, pts)]
    if exact:
        return exact
    scaled = [eid for eid, q in cands if q.shape == pts.shape and _same_up_to_scale(q, pts)]
    if scaled:
        return scaled
    if len(pts) < 3:
        return []  # (two poles: every segment has the same distance profile)
    sig = _shape_of(pts)
    errs = [float(np.abs(_shape_of(q) - sig).max()) if q.shape == pts.shape else math.inf
            for _, q in cands]
    return [eid for (eid, _), e in zip(cands, errs) if e < 1e-9]
