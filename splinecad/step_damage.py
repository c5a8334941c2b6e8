"""What a damaged STEP file may have changed, named: the records :func:`read_step` keeps.

In a file with problems, OCCT's transfer heals what it can: it rebuilds a face that holds a
malformed entity (the ranges of its other edges may change), adds or drops seams, heals a
shell some of whose faces are gone, transfers an edge on its own when what held it is cut
off, and drops an edge that has only a pcurve when it cannot build its 3-D curve.  Each
function here walks the scan (:mod:`splinecad.step_syntax`) to name every record so
touched, or every curve so lost, with the entity the file gives it.
"""

from __future__ import annotations

import re
from typing import Any

from .step_graph import edge_curves, walk_down
from .step_match import FACES, face_edges
from .step_records import StepCurve, StepProblem
from .step_syntax import Ref, StepModel

__all__: list[str] = []


def _without_repaired(name: str, model: StepModel, recs: list[StepCurve], touched: set[int],
                      problems: list[StepProblem], edits: dict[int, str],
                      suspects: set[int] | None = None) -> list[StepCurve]:
    """The records whose EDGE_CURVE does not depend on an entity the repair changed or
    removed, or that is malformed (``suspects``, which include ``touched``), nor bounds a
    face that does (OCCT's healing rebuilds such a face: the ranges of all its edges may
    change); each B-spline curve so left out, or no longer used by the entity the repair
    changed, is named in ``problems``."""
    touched_or_bad = set(touched) | (suspects or set())
    refs = model.referrers()
    above = set(touched_or_bad)
    stack = list(touched_or_bad)
    while stack:
        for u in refs.get(stack.pop(), ()):
            if u not in above:
                above.add(u)
                stack.append(u)
    edges = edge_curves(model)
    hit = {e for e in above if e in edges}
    # a face holding a changed or malformed entity (its surface, a bound, an edge) is healed
    # by OCCT: its other edges come through, but their ranges may be OCCT's new ones
    faced: dict[int, int] = {}
    for f in sorted(above):
        if f in model.entities and any(t in model.entities[f].parts for t in FACES):
            for e in face_edges(model, f):
                if e not in hit:
                    faced.setdefault(e, f)
    reported: set[int] = set(touched_or_bad)  # (a malformed curve is named already)
    for e in sorted(hit):
        c = edges[e].curve
        ent = _unreported_bspline(model, c, reported)
        if ent is None:
            continue
        cause = touched_or_bad & _below(model, e)
        why = f"#{min(cause)}" if cause else "a malformed entity"
        problems.append(StepProblem(name, c, "transfer", f"left out: its EDGE_CURVE #{e} depends"
                                    f" on {why}, which is malformed",
                                    model.line_of(ent.start)))
    present = {r.entity for r in recs if r.edge_entity in faced}
    for e in sorted(faced):
        c = edges[e].curve
        ent = _unreported_bspline(model, c, reported)
        if ent is None:
            continue
        f = faced[e]
        cause = touched_or_bad & _below(model, f, depth=12)
        why = f"#{min(cause)}" if cause else "a malformed entity"
        how = ("" if c in present else
               " (it did not come through)")
        problems.append(StepProblem(name, c, "affected", f"its EDGE_CURVE #{e} bounds face #{f},"
                                    f" which holds {why}, which is malformed: OCCT's healing of"
                                    f" the face may have changed the edge's range{how}",
                                    model.line_of(ent.start)))
    kept = [r for r in recs if r.edge_entity not in hit]
    present = {r.entity for r in kept}
    for t in sorted(touched):
        before = set(model.entities[t].refs) if t in model.entities else set()
        after = {int(x) for x in re.findall(r"#(\d+)", edits.get(t, ""))[1:]}
        for c in sorted(before - after):
            ent = model.entities.get(c)
            if ent is None or not ent.is_bspline_curve() or c in present or c in reported:
                continue
            reported.add(c)
            problems.append(StepProblem(name, c, "transfer", f"left out: #{t}, which uses it,"
                                        " is malformed", model.line_of(ent.start)))
    for r in kept:  # face boundary / curve set curves (no EDGE_CURVE): the chain using them
        if r.edge_entity is not None or r.entity is None or r.entity in reported:
            continue
        bad_users = _carriers_above(model, r.entity, refs) & above
        if bad_users:
            reported.add(r.entity)
            u = min(bad_users)
            problems.append(StepProblem(name, r.entity, "affected", f"#{u}"
                                        f" {model.entities[u].types[0]}, which uses it, holds a"
                                        " malformed entity: OCCT may have dropped or changed"
                                        " its edges",
                                        model.line_of(model.entities[r.entity].start)))
    added = {r.made_from for r in kept if r.made_from is not None}
    for f in sorted(above):
        fe = model.entities.get(f)
        if fe is None or not any(t in fe.parts for t in FACES):
            continue
        cause = touched_or_bad & _below(model, f, depth=12)
        why = f"#{min(cause)}" if cause else "a malformed entity"
        if f in added:
            problems.append(StepProblem(name, f, "affected", f"the edge(s) OCCT added to face"
                                        f" #{f} (which holds {why}, which is malformed) may"
                                        " differ", model.line_of(fe.start)))
        elif _may_be_closed(model, fe):
            # OCCT's healing adds a seam to a face on a closed surface; on a face it healed
            # (or dropped) that seam may be missing, and no entity of the file is its own
            problems.append(StepProblem(name, f, "affected", f"{fe.types[0]} #{f} holds {why},"
                                        " which is malformed: the seam OpenCASCADE's healing"
                                        " adds to a face on a closed surface may be missing"
                                        " or differ", model.line_of(fe.start)))
    return kept


def _unreported_bspline(model: StepModel, c: int | None, reported: set[int]) -> Any:
    """The B-spline curve entity ``c`` if no problem names it yet (then it is marked)."""
    ent = model.entities.get(c) if c is not None else None
    if ent is None or not ent.is_bspline_curve() or ent.id in reported:
        return None
    reported.add(ent.id)
    return ent


def _may_be_closed(model: StepModel, face: Any) -> bool:
    """A face whose surface is not a plane (one OCCT may close with a seam); also when its
    surface is not in the file (it cannot be told)."""
    for r in face.refs:
        s = model.entities.get(r)
        if s is not None and any(t in s.parts for t in ("FACE_BOUND", "FACE_OUTER_BOUND")):
            continue
        return s is None or "PLANE" not in s.parts
    return True


def _same_twice(model: StepModel) -> set[int]:
    """The ids defined twice by the same statement (a duplicated line): nothing is changed."""
    out = set()
    for eid, start, end in model.duplicates:
        e = model.entities.get(eid)
        if e is not None and re.sub(r"\s+", "", model.text[start:end]) \
                == re.sub(r"\s+", "", model.text[e.start:e.end]):
            out.add(eid)
    return out


def _without_unknown(name: str, model: StepModel, recs: list[StepCurve],
                     problems: list[StepProblem]) -> list[StepCurve]:
    """In a file with problems, the curves OCCT made that no entity of the scan accounts for
    (OCCT's parser also reads past what the scan could not: an unterminated string) are not
    vouched for: left out, and said."""
    on_edges = {ref.curve for ref in edge_curves(model).values()}

    def known(r: StepCurve) -> bool:
        if r.edge_entity in model.entities or r.made_from in model.entities:
            return True  # (an edge of the curve no EDGE_CURVE of the file accounts for: not)
        return r.entity in model.entities and r.entity not in on_edges

    unknown = [r for r in recs if not known(r)]
    if not unknown:
        return recs
    problems.append(StepProblem(name, None, "transfer", f"left out: {len(unknown)} curve(s)"
                                " OpenCASCADE built that match no entity the scan could read"
                                " (the file has problems)"))
    return [r for r in recs if known(r)]


def _name_the_detached(name: str, model: StepModel, recs: list[StepCurve],
                       problems: list[StepProblem]) -> None:
    """In a file with problems: each record whose ``EDGE_CURVE`` no shape representation of
    the file reaches any more (the face, shell or solid holding it cut off by a truncation,
    deleted or malformed) is named: OCCT transfers such an edge on its own, out of its face,
    and its range may not be the one the whole file gives."""
    named = {p.entity for p in problems}
    todo = [r for r in recs if r.edge_entity is not None and r.edge_entity not in named
            and r.entity not in named]
    seams = [r for r in recs if r.made_from is not None and r.made_from not in named]
    if not todo and not seams:
        return
    reps = [e.id for e in model.entities.values()
            if any(t.endswith("REPRESENTATION") and t != "DEFINITIONAL_REPRESENTATION"
                   for t in e.parts)]
    reached = walk_down(model, reps, lambda e: "EDGE_CURVE" not in e.parts)
    # a representation whose context (units, uncertainty) is gone: OCCT reads its shape with
    # its default units and precision, and the ranges of all its edges may change
    unitless: dict[int, tuple[int, int]] = {}
    for rid in reps:
        rep = model.entities[rid]
        vals = next(v for t, v in rep.parts.items() if t.endswith("REPRESENTATION"))
        ctx = vals[-1] if vals else None
        if isinstance(ctx, Ref) and int(ctx) not in model.entities:
            for x in walk_down(model, [rid], lambda e: "EDGE_CURVE" not in e.parts):
                unitless.setdefault(x, (rid, int(ctx)))
    for r in recs:
        hit = next((x for x in (r.edge_entity, r.made_from) if x is not None and x in unitless
                    and x not in named), None)
        if hit is None or r.entity in named:
            continue
        named.add(hit)
        rep_id, ctx_id = unitless[hit]
        problems.append(StepProblem(name, hit, "affected", f"the context #{ctx_id} (units,"
                                    f" uncertainty) of #{rep_id} {model.entities[rep_id].types[0]},"
                                    " which holds it, is missing: OCCT reads it with its default"
                                    " units and precision, so its range may differ",
                                    model.line_of(model.entities[hit].start)))
    # a shell some of whose faces are gone: OCCT heals the shell that is left as a whole,
    # and the ranges of the edges of its other faces may change too
    gapped: dict[int, tuple[int, int]] = {}
    faces: dict[int, tuple[int, int]] = {}
    dropped = {p.entity for p in problems if p.kind == "transfer" and p.entity is not None
               and p.entity in model.entities
               and any(t in model.entities[p.entity].parts for t in FACES)}
    for sh in model.entities.values():
        if not any(t in sh.parts for t in ("CLOSED_SHELL", "OPEN_SHELL", "CONNECTED_FACE_SET")):
            continue
        gone = [f for f in sh.refs if f not in model.entities or f in dropped]
        for f in sh.refs if gone else ():
            if f in model.entities:
                faces.setdefault(f, (sh.id, gone[0]))
                for ec in face_edges(model, f):
                    gapped.setdefault(ec, (sh.id, gone[0]))
    for r in seams:  # an edge OCCT added to a face of such a shell (a seam)
        mf = r.made_from
        if mf is not None and mf in faces and mf not in named:
            named.add(mf)
            shell, face = faces[mf]
            problems.append(StepProblem(name, mf, "affected", f"the edge(s) OCCT added to face"
                                        f" #{mf} may differ: its shell #{shell} misses face"
                                        f" #{face} (cut off, deleted, malformed or not"
                                        " transferred), and OCCT heals the shell that is left",
                                        model.line_of(model.entities[mf].start)))
    for r in todo:
        ed = r.edge_entity
        if ed is None or ed in named or ed not in model.entities:
            continue
        if ed in gapped:
            named.add(ed)
            shell, face = gapped[ed]
            problems.append(StepProblem(name, ed, "affected", f"EDGE_CURVE #{ed} bounds a face of"
                                        f" #{shell} {model.entities[shell].types[0]}, whose face"
                                        f" #{face}"
                                        " is missing (cut off, deleted, malformed or not"
                                        " transferred): OCCT heals"
                                        " the shell that is left, so the edge's range may"
                                        " differ", model.line_of(model.entities[ed].start)))
            continue
        if ed in reached:
            continue
        named.add(ed)
        problems.append(StepProblem(name, ed, "affected", f"EDGE_CURVE #{ed} is in no shape"
                                    " representation of the file any more (what held it is"
                                    " cut off, deleted or malformed): OpenCASCADE transferred"
                                    " it on its own, so its range is OCCT's and may differ",
                                    model.line_of(model.entities[ed].start)))


def _name_used_by_broken(name: str, model: StepModel, recs: list[StepCurve],
                         problems: list[StepProblem]) -> None:
    """Each record whose curve entity or ``EDGE_CURVE`` a statement the scan could not parse
    refers to is named: that use of it is lost or changed in OCCT's transfer (a record that
    still carries its id may be an equal curve of another entity; an edge of two faces, one
    of them healed, may get another range)."""
    named = {p.entity for p in problems}
    have = {r.entity for r in recs if r.entity is not None} \
        | {r.edge_entity for r in recs if r.edge_entity is not None}
    for bid, (start, end, _) in sorted(model.broken.items()):
        used = {int(x) for x in re.findall(r"#(\d+)", model.text[start:end])} - {bid}
        for c in sorted(used & have - named):  # (a curve, or an EDGE_CURVE: its face's use)
            named.add(c)
            problems.append(StepProblem(name, c, "affected", f"#{bid}, which uses it, is"
                                        " malformed: OCCT may have dropped or changed that use"
                                        " of it", model.line_of(model.entities[c].start)))


def _name_the_missing(name: str, model: StepModel, recs: list[StepCurve], bad: dict[int, str],
                      problems: list[StepProblem]) -> None:
    """In a file with problems: each 3-D B-spline curve entity that gave no curve and that no
    problem names yet (what used it may be the corrupted reference) becomes a problem."""
    named = {p.entity for p in problems} | set(bad) | {r.entity for r in recs}
    if not recs:  # nothing came through: neither did any face (nor a seam OCCT adds to one)
        for e in model.entities.values():
            if e.id not in named and any(t in e.parts for t in FACES):
                problems.append(StepProblem(name, e.id, "transfer", f"{e.types[0]} did not come"
                                            " through OCCT's transfer (nothing did)",
                                            model.line_of(e.start)))
    for e in model.entities.values():
        if e.id in named or not e.is_bspline_curve():
            continue
        base = e.parts.get("B_SPLINE_CURVE") if e.complex else next(iter(e.parts.values()))
        cps = base[2 if not e.complex else 1] if base and len(base) > 2 else None
        first = model.entities.get(int(cps[0])) if isinstance(cps, list) and cps \
            and isinstance(cps[0], Ref) else None
        vals = first.parts.get("CARTESIAN_POINT") if first is not None else None
        if not vals or not isinstance(vals[-1], list) or len(vals[-1]) != 3:
            continue  # a pcurve's 2-D curve: never a record of its own
        problems.append(StepProblem(name, e.id, "transfer", "this B-spline curve gave no curve:"
                                    " nothing in the file uses it, or what used it is"
                                    " malformed", model.line_of(e.start)))


def _carriers_above(model: StepModel, eid: int, refs: dict[int, list[int]],
                    depth: int = 8) -> set[int]:
    """The entities that carry curve ``eid`` into a face boundary, walked up to the bounded
    surface (not the sets above it, which hold other faces too)."""
    out: set[int] = set()
    frontier = [eid]
    for _ in range(depth):
        nxt = []
        for x in frontier:
            for u in refs.get(x, ()):
                if u in out or u not in model.entities:
                    continue
                parts = model.entities[u].parts
                if not _CARRIERS.intersection(parts) or "GEOMETRIC_SET" in parts \
                        or "GEOMETRIC_CURVE_SET" in parts:
                    continue
                out.add(u)
                if "CURVE_BOUNDED_SURFACE" not in parts:
                    nxt.append(u)
        frontier = nxt
    return out


def _below(model: StepModel, eid: int, depth: int = 6) -> set[int]:
    out: set[int] = set()
    frontier = [eid]
    for _ in range(depth):
        nxt = []
        for r in frontier:
            e = model.entities.get(r)
            if e is None:
                continue
            for x in e.refs:
                if x not in out:
                    out.add(x)
                    nxt.append(x)
        frontier = nxt
    return out | {eid}


def _name_lost_pcurve_edges(name: str, model: StepModel, pcurve_only: dict[int, Any],
                            out: list[StepCurve], tr: Any, shape: Any,
                            edge_index: dict[Any, int], bad: dict[int, str],
                            problems: list[StepProblem]) -> None:
    """Each ``EDGE_CURVE`` whose only geometry is a pcurve (a 2-D curve on a surface, no 3-D
    curve in the file) that gave no edge of OCCT's shape is a problem: OCCT's transfer drops
    such an edge when it cannot build its 3-D curve, and says nothing."""
    from OCP.TopAbs import TopAbs_EDGE
    from OCP.TopExp import TopExp
    from OCP.TopLoc import TopLoc_Location
    from OCP.TopTools import TopTools_IndexedMapOfShape

    got = {r.edge_entity for r in out}
    if not set(pcurve_only) - got:
        return
    emap = TopTools_IndexedMapOfShape()
    if not shape.IsNull():
        TopExp.MapShapes_s(shape, TopAbs_EDGE, emap)
    for i in range(1, emap.Extent() + 1):  # (its 3-D curve may be no B-spline: no record)
        edge = emap.FindKey(i)
        ent = tr.EntityFromShapeResult(edge, 1)
        if ent is None:
            ent = tr.EntityFromShapeResult(edge.Located(TopLoc_Location()), 1)
        if ent is not None and ent in edge_index:
            got.add(edge_index[ent])
    for eid, ref in sorted(pcurve_only.items()):
        if eid in got or ref.curve in bad or eid not in model.entities:
            continue
        c = model.entities.get(ref.curve) if ref.curve is not None else None
        on = f"#{c.id} {c.types[0]}" if c is not None else "a curve not in the file"
        who = c if c is not None and c.is_bspline_curve() else model.entities[eid]
        problems.append(StepProblem(
            name, who.id, "transfer", f"EDGE_CURVE #{eid} has only a pcurve"
            f" ({' > '.join(ref.via)}, on {on}), no 3-D curve, and OpenCASCADE's transfer"
            " gave no edge for it (dropped)", model.line_of(who.start)))


#: Entities that carry a curve into a face boundary or a set, walked up from the curve.
_CARRIERS = frozenset({"SURFACE_CURVE", "SEAM_CURVE", "INTERSECTION_CURVE",
                       "BOUNDED_SURFACE_CURVE", "TRIMMED_CURVE", "PCURVE",
                       "DEFINITIONAL_REPRESENTATION", "COMPOSITE_CURVE_SEGMENT",
                       "COMPOSITE_CURVE", "BOUNDARY_CURVE", "OUTER_BOUNDARY_CURVE",
                       "COMPOSITE_CURVE_ON_SURFACE", "CURVE_BOUNDED_SURFACE",
                       "GEOMETRIC_CURVE_SET", "GEOMETRIC_SET", "OFFSET_CURVE_3D"})


def _via(model: StepModel, eid: int, refs: dict[int, list[int]], depth: int = 5) -> str | None:
    """``"#136 SURFACE_CURVE < #137 COMPOSITE_CURVE_SEGMENT < ..."``: the chain of
    entities that uses curve ``eid`` (first user at each step), up to a face or a set."""
    chain = []
    cur = eid
    for _ in range(depth):
        users = [u for u in refs.get(cur, ()) if u in model.entities
                 and _CARRIERS.intersection(model.entities[u].parts)]
        if not users:
            break
        cur = users[0]
        u = model.entities[cur]
        kind = next((t for t in u.types if t in _CARRIERS), u.types[0])
        chain.append(f"#{cur} {kind}")
        if kind in ("CURVE_BOUNDED_SURFACE", "GEOMETRIC_CURVE_SET", "GEOMETRIC_SET"):
            break
    return " < ".join(chain) if chain else None


