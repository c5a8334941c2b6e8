"""What a STEP file says about its curves: the edges on them, and the solid and product.

Pure Python over a :class:`splinecad.step_syntax.StepModel` (no CAD kernel):

- :func:`edge_curves`: every ``EDGE_CURVE`` with the curve entity it lies on
  (through ``SURFACE_CURVE`` / ``SEAM_CURVE`` / ``INTERSECTION_CURVE`` and
  ``TRIMMED_CURVE``) and its ``same_sense`` flag;
- :func:`owners`: for each edge, the solid (or shell, surface model, curve set)
  it belongs to and the product whose shape representation holds that solid.

Examples
--------
>>> from splinecad.step_syntax import scan
>>> m = scan("ISO-10303-21;HEADER;ENDSEC;DATA;#1=CARTESIAN_POINT('',(0.,0.,0.));"
...          "#2=VERTEX_POINT('',#1);#3=LINE('',#1,#1);#4=EDGE_CURVE('',#2,#2,#3,.T.);"
...          "ENDSEC;END-ISO-10303-21;")
>>> edge_curves(m)
{4: EdgeRef(edge=4, curve=3, same_sense=True, via=())}
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from dataclasses import dataclass
from typing import Any

from .step_syntax import Entity, Ref, StepModel, Str

__all__ = ["EdgeRef", "Owner", "edge_curves", "set_curves", "curve_users", "owners", "walk_down"]

#: Curve entities whose first curve parameter is the 3-D curve they stand for.
_CURVE_WRAPPERS = {"SURFACE_CURVE": 1, "SEAM_CURVE": 1, "INTERSECTION_CURVE": 1,
                   "BOUNDED_SURFACE_CURVE": 1, "TRIMMED_CURVE": 1}

#: Topological / shape-model entities that own edges, in order of preference.
_SOLIDS = ("MANIFOLD_SOLID_BREP", "BREP_WITH_VOIDS", "FACETED_BREP", "SHELL_BASED_SURFACE_MODEL",
           "FACE_BASED_SURFACE_MODEL", "EDGE_BASED_WIREFRAME_MODEL",
           "SHELL_BASED_WIREFRAME_MODEL", "GEOMETRIC_CURVE_SET", "GEOMETRIC_SET")

#: Entity types never walked through when looking for a solid's edges.
_STOP = frozenset({"EDGE_CURVE", "CARTESIAN_POINT", "DIRECTION", "VERTEX_POINT",
                   "AXIS2_PLACEMENT_3D", "PLANE", "CYLINDRICAL_SURFACE", "CONICAL_SURFACE",
                   "SPHERICAL_SURFACE", "TOROIDAL_SURFACE", "B_SPLINE_SURFACE_WITH_KNOTS",
                   "LINE", "CIRCLE", "ELLIPSE", "VECTOR"})


@dataclass(frozen=True)
class EdgeRef:
    """An ``EDGE_CURVE``: its id, the id of its curve entity, its ``same_sense``, and the
    entities between them (``"#566 SURFACE_CURVE"``; a ``PCURVE`` when the edge has only a
    pcurve: then ``curve`` is its 2-D curve)."""

    edge: int
    curve: int | None
    same_sense: bool | None
    via: tuple[str, ...] = ()


@dataclass(frozen=True)
class Owner:
    """The solid an edge belongs to and the product that holds the solid (where the file
    says), as ``"#id TYPE 'name'"`` labels."""

    solid: str | None
    product: str | None


def _resolve_curve(model: StepModel, ref: Any, depth: int = 0,
                   via: list[str] | None = None) -> int | None:
    if not isinstance(ref, Ref) or depth > 8:
        return None
    e = model.entities.get(int(ref))
    if e is None:
        return int(ref)
    for name, idx in _CURVE_WRAPPERS.items():
        if name in e.parts:
            vals = e.parts[name]
            at = idx - 1 if e.complex else idx  # (a complex part has no name of its own)
            if len(vals) > at:
                if via is not None:
                    via.append(f"#{e.id} {name}")
                return _resolve_curve(model, vals[at], depth + 1, via)
    if "PCURVE" in e.parts:  # the curve is the one item of its definitional representation
        vals = e.parts["PCURVE"]
        at = 1 if e.complex else 2
        rep = model.entities.get(int(vals[at])) if len(vals) > at and isinstance(
            vals[at], Ref) else None
        rvals = None if rep is None else next(
            (rep.parts[t] for t in ("REPRESENTATION", "DEFINITIONAL_REPRESENTATION")
             if t in rep.parts and len(rep.parts[t]) == 3), None)
        items = rvals[1] if rvals is not None else None
        if isinstance(items, list) and len(items) == 1:
            if via is not None:
                via.append(f"#{e.id} PCURVE")
            return _resolve_curve(model, items[0], depth + 1, via)
    return e.id


def edge_curves(model: StepModel) -> dict[int, EdgeRef]:
    """Every ``EDGE_CURVE`` (by id) with its curve entity and orientation."""
    out = {}
    for e in model.entities.values():
        vals = e.parts.get("EDGE_CURVE")
        if vals is None or len(vals) < 5:
            continue
        sense = vals[4]
        same = None if not isinstance(sense, str) else {"T": True, "F": False}.get(str(sense))
        via: list[str] = []
        out[e.id] = EdgeRef(e.id, _resolve_curve(model, vals[3], 0, via), same, tuple(via))
    return out


def set_curves(model: StepModel) -> dict[int, int]:
    """Curves listed (directly or trimmed) in a ``GEOMETRIC_CURVE_SET`` / ``GEOMETRIC_SET``:
    curve entity id -> set id (readers make an edge of each)."""
    out: dict[int, int] = {}
    for kind in ("GEOMETRIC_CURVE_SET", "GEOMETRIC_SET"):
        for e in model.of_type(kind):
            vals = e.parts[kind]
            items = vals[1] if len(vals) > 1 and isinstance(vals[1], list) else []
            for item in items:
                c = _resolve_curve(model, item)
                if c is not None:
                    out.setdefault(c, e.id)
    return out


def curve_users(edges: dict[int, EdgeRef]) -> dict[int, list[int]]:
    """For each curve entity, the ``EDGE_CURVE`` ids on it."""
    out: dict[int, list[int]] = {}
    for ref in edges.values():
        if ref.curve is not None:
            out.setdefault(ref.curve, []).append(ref.edge)
    return out


def label(e: Entity | None) -> str | None:
    """``"#id TYPE 'name'"`` for an entity (the name when its first parameter is a string)."""
    if e is None:
        return None
    name = e.types[0]
    vals = e.parts[name]
    text = f"#{e.id} {name}"
    if vals and isinstance(vals[0], Str) and vals[0]:
        text += f" {str(vals[0])!r}"
    return text


def owners(model: StepModel) -> dict[int, Owner]:
    """For each ``EDGE_CURVE`` id, the solid holding it and that solid's product."""
    out: dict[int, Owner] = {}
    refs: dict[int, list[int]] | None = None
    for kind in _SOLIDS:
        for solid in model.of_type(kind):
            edges = _edges_below(model, solid)
            if not edges:
                continue
            if refs is None:
                refs = model.referrers()
            owner = Owner(label(solid), _product_of(model, solid.id, refs))
            for eid in edges:
                out.setdefault(eid, owner)
    return out


def walk_down(model: StepModel, starts: Iterable[int],
              descend: Callable[[Entity], bool]) -> set[int]:
    """Every id reached from ``starts`` through references, going on below an entity only
    where ``descend(entity)`` (ids the file does not define are reached, not gone below)."""
    seen: set[int] = set()
    stack = list(starts)
    while stack:
        r = stack.pop()
        if r in seen:
            continue
        seen.add(r)
        e = model.entities.get(r)
        if e is not None and descend(e):
            stack.extend(x for x in e.refs if x not in seen)
    return seen


def _edges_below(model: StepModel, top: Entity) -> list[int]:
    seen = walk_down(model, [r for r in top.refs if r != top.id],
                     lambda e: e.id != top.id and "EDGE_CURVE" not in e.parts
                     and not _STOP.intersection(e.parts))
    return sorted(r for r in seen if r in model.entities
                  and "EDGE_CURVE" in model.entities[r].parts)


def _product_of(model: StepModel, solid: int, refs: dict[int, list[int]]) -> str | None:
    """The product whose shape representation (directly or through representation
    relationships) holds ``solid``."""
    reps = [r for r in refs.get(solid, []) if any(t.endswith("REPRESENTATION")
                                                  for t in model.entities[r].parts)]
    seen: set[int] = set()
    while reps:
        rep = reps.pop()
        if rep in seen:
            continue
        seen.add(rep)
        for user in refs.get(rep, []):
            u = model.entities[user]
            if "SHAPE_DEFINITION_REPRESENTATION" in u.parts:
                found = _product_of_definition(model, u.parts["SHAPE_DEFINITION_REPRESENTATION"])
                if found:
                    return found
            if any("REPRESENTATION_RELATIONSHIP" in t for t in u.parts):
                reps.extend(r for r in u.refs if r != rep and r in model.entities
                            and any(t.endswith("REPRESENTATION")
                                    for t in model.entities[r].parts))
    return None


def _product_of_definition(model: StepModel, sdr: list[Any]) -> str | None:
    ent = model.entities
    chain = [("PRODUCT_DEFINITION_SHAPE", 2), ("PRODUCT_DEFINITION", 2),
             (None, 2)]  # the formation (any of its subtypes) -> the product
    ref = sdr[0] if sdr else None
    for name, idx in chain:
        e = ent.get(int(ref)) if isinstance(ref, Ref) else None
        if e is None:
            return None
        vals = e.parts.get(name) if name else next(iter(e.parts.values()))
        if vals is None or len(vals) <= idx:
            return None
        ref = vals[idx]
    prod = ent.get(int(ref)) if isinstance(ref, Ref) else None
    if prod is None or "PRODUCT" not in prod.parts:
        return None
    vals = prod.parts["PRODUCT"]
    pid = str(vals[0]) if vals and isinstance(vals[0], str) else ""
    name = str(vals[1]) if len(vals) > 1 and isinstance(vals[1], str) else ""
    return f"#{prod.id} PRODUCT {pid!r}" + (f" ({name!r})" if name and name != pid else "")
