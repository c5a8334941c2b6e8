"""Reading the B-spline curves of a STEP file: checked, named by entity, never a crash.

OpenCASCADE's ``STEPControl_Reader`` says "done" on files it could not parse,
turns corrupted numbers into garbage, transfers nothing at all when one
entity is bad, and crashes the process on some one-character edits.  So
:func:`read_step`:

1. scans the file in pure Python (:mod:`splinecad.step_syntax`): every
   syntax failure, undefined reference and non-finite number, and every
   B-spline curve entity OCCT's ``Geom_BSplineCurve`` would refuse (degree,
   multiplicities, knot order, counts, weights), each with its entity ``#id``;
2. with ``errors="raise"`` (the default) raises :class:`StepFileError` listing
   them before OCCT sees the file; with ``errors="collect"`` replaces each
   bad B-spline entity by a placeholder (dropped from the result) so that
   OCCT transfers every other curve;
3. runs OCCT's reader in this process when the scan cleared the file, and in
   a child process with a time limit when it did not (the safety net: what
   the scan could not repair may crash OCCT);
4. checks what came through: OCCT's own parser failures
   (``ModelCheckList``) and every B-spline curve entity of an ``EDGE_CURVE``
   that has no curve in the result;
5. names each curve: its STEP entity, the ``EDGE_CURVE`` with its range and
   ``same_sense``, and the solid and product the file puts it in.
"""

from __future__ import annotations

import dataclasses
import math
import os
import pickle
import re
import subprocess
import sys
import tempfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

import numpy as np

from .bspline import BSplineCurve
from .errors import NonFiniteError, SplineError, StepFileError
from .occ import EdgeCurve
from .step_graph import edge_curves, owners, set_curves
from .step_repair import plan_repairs
from .step_syntax import Ref, StepModel, bspline_data, check_bspline_curves, repaired_text, scan
from .step_types import check_types

__all__ = ["StepCurve", "StepProblem", "StepReadResult", "read_step", "DEFAULT_TIMEOUT"]

Errors = Literal["raise", "collect"]

#: Seconds OCCT's reader may take in the child process (files the scan could not clear).
DEFAULT_TIMEOUT = 120.0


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
        "occt" (a failure OCCT's parser reported), "structure" or "crash".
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
            where += f" (line {self.line})"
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
        ``entity`` is the pcurve's 2-D curve).
    """

    entity: int | None = None
    edge_entity: int | None = None
    same_sense: bool | None = None
    solid: str | None = None
    product: str | None = None
    file: str = ""
    via: str | None = None


@dataclass(frozen=True)
class StepReadResult:
    """What :func:`read_step` with ``errors="collect"`` returns.

    Attributes
    ----------
    path : Path
    curves : list of StepCurve
        Every curve that could be read (their ``edge`` is None when OCCT ran in
        a child process: ``isolated``).
    problems : list of StepProblem
    isolated : bool
        OCCT's reader ran in a child process (the scan found problems it could not
        repair).
    """

    path: Path
    curves: list[StepCurve] = field(default_factory=list)
    problems: list[StepProblem] = field(default_factory=list)
    isolated: bool = False

    @property
    def ok(self) -> bool:
        return not self.problems


def _fail(path: Path, problems: list[StepProblem], limit: int = 6) -> StepFileError:
    lines = [f"  {str(p).split(': ', 1)[1] if str(p).startswith(str(path)) else p}"
             for p in problems[:limit]]
    more = len(problems) - limit
    if more > 0:
        lines.append(f"  ... and {more} more")
    msg = (f"STEP file {str(path)!r} has {len(problems)} problem(s):\n" + "\n".join(lines)
           + "\n(read_step(path, errors='collect') returns the curves that can be read and"
             " the list of problems)")
    return StepFileError(msg, path=str(path), problems=tuple(problems))


def read_step(path: str | os.PathLike[str], *, periodic: bool = True, convert: bool = False,
              errors: Errors = "raise",
              timeout: float = DEFAULT_TIMEOUT) -> Any:
    """The B-spline curves of a STEP file, each with its edge and STEP entity.

    Parameters
    ----------
    path : str or PathLike
    periodic : bool
        Turn open curves that are exactly un-periodized closed ones back into
        closed splinecad curves (see :mod:`splinecad.step`).  ``False`` returns
        the curves as OCCT's reader gives them.
    convert : bool
        Also return edges on other curve types, converted to B-splines.
    errors : {"raise", "collect"}
        ``"raise"``: any problem raises :class:`StepFileError`.  ``"collect"``:
        return a :class:`StepReadResult` with every curve that could be read and
        the list of problems (never raises for the file's content).
    timeout : float
        Seconds allowed to OCCT's reader when it runs in a child process.

    Returns
    -------
    list of StepCurve, or StepReadResult with ``errors="collect"``

    Raises
    ------
    StepFileError
        A missing file; with ``errors="raise"`` also a malformed one: the message
        names the file, each problem's entity ``#id`` and the reason.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> from splinecad import BSplineCurve, knots, step
    >>> c = BSplineCurve([[0, 0, 0], [1, 2, 0], [3, 2, 1], [4, 0, 0]],
    ...                  knots.clamped_uniform(4, 3), 3)
    >>> path = step.write_step(c, pathlib.Path(tempfile.mkdtemp()) / "c.step")
    >>> (rec,) = read_step(path)
    >>> rec.curve == c, rec.entity is not None
    (True, True)
    >>> bad = path.with_name("bad.step")
    >>> _ = bad.write_text(path.read_text().replace("(4,4),(", "(4,5),("))
    >>> res = read_step(bad, errors="collect")
    >>> res.curves, [p.kind for p in res.problems]
    ([], ['bspline'])
    """
    if errors not in ("raise", "collect"):
        raise SplineError(f"errors must be 'raise' or 'collect', got {errors!r}")
    if not isinstance(path, (str, os.PathLike)):
        raise StepFileError(f"path must be a str or os.PathLike, got {type(path).__name__}")
    src = Path(path)
    if not src.is_file():
        raise StepFileError(f"STEP file {str(src)!r} does not exist or is not a file",
                            path=str(src))
    try:
        data = src.read_bytes()
    except OSError as exc:
        raise StepFileError(f"cannot read STEP file {str(src)!r}: {exc}", path=str(src)) from None
    name = str(src)
    if not data.strip():
        problems = [StepProblem(name, None, "structure", "the file is empty")]
        return _finish(src, [], problems, errors, False)
    model = scan(data)
    bad = check_bspline_curves(model)
    typed = check_types(model, skip=set(bad))
    for p in typed:  # a B-spline curve entity that is not a complete instance
        if p.entity is not None and p.entity in model.entities \
                and model.entities[p.entity].is_bspline_curve():
            bad.setdefault(p.entity, p.reason)
    problems = [StepProblem(name, p.entity, p.kind, p.reason, p.line) for p in model.problems]
    if problems and errors == "raise":
        raise _fail(src, problems)
    if any(p.kind == "structure" and p.entity is None and "start" in p.reason
           for p in problems) or not model.entities:
        if not problems:
            problems.append(StepProblem(name, None, "structure", "no entities in DATA"))
        return _finish(src, [], problems, errors, False)
    top = max([*model.entities, *model.broken, 0]) + 1
    plan = plan_repairs(model, [p for p in typed if p.entity not in bad], next_id=top)
    text, handled = repaired_text(model, bad, plan.edits, plan.extra, plan.next_id)
    handled |= {p.entity for p in typed if p.entity is not None}
    cleared = all(p.entity in handled for p in model.problems)
    recs: list[StepCurve] | None = None
    isolated = False
    if cleared:
        recs, more = _read_checked(src, model, text, bad, convert)
        if recs is None and errors == "raise":  # OCCT's parser failed: do not transfer
            return _finish(src, [], problems + more, errors, False)
    if recs is None:
        recs, more = _read_isolated(src, text, bad, convert, timeout)
        isolated = True
    problems += more
    if plan.changed or plan.removed:
        recs = _without_repaired(name, model, recs, plan.changed | plan.removed, problems,
                                 plan.edits)
    if problems:
        _name_the_missing(name, model, recs, bad, problems)
    if periodic:
        from .step import _as_closed

        recs = [_reperiodized(r, _as_closed) for r in recs]
    return _finish(src, recs, problems, errors, isolated)


def _finish(src: Path, recs: list[StepCurve], problems: list[StepProblem], errors: Errors,
            isolated: bool) -> Any:
    if errors == "raise":
        if problems:
            raise _fail(src, problems)
        return recs
    return StepReadResult(src, recs, problems, isolated)


def _reperiodized(rec: StepCurve, as_closed: Any) -> StepCurve:
    closed = as_closed(rec.curve)
    return rec if closed is None else dataclasses.replace(rec, curve=closed)


def _without_repaired(name: str, model: StepModel, recs: list[StepCurve], touched: set[int],
                      problems: list[StepProblem], edits: dict[int, str]) -> list[StepCurve]:
    """The records whose EDGE_CURVE does not depend on an entity the repair changed or
    removed; each B-spline curve so left out, or no longer used by the entity the repair
    changed, is named in ``problems``."""
    refs = model.referrers()
    above = set(touched)
    stack = list(touched)
    while stack:
        for u in refs.get(stack.pop(), ()):
            if u not in above:
                above.add(u)
                stack.append(u)
    edges = edge_curves(model)
    hit = {e for e in above if e in edges}
    reported: set[int] = set()
    for e in sorted(hit):
        c = edges[e].curve
        ent = model.entities.get(c) if c is not None else None
        if ent is None or not ent.is_bspline_curve() or c in reported:
            continue
        reported.add(ent.id)
        cause = touched & _below(model, e)
        why = f"#{min(cause)}" if cause else "a malformed entity"
        problems.append(StepProblem(name, c, "transfer", f"left out: its EDGE_CURVE #{e} depends"
                                    f" on {why}, which is malformed",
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
    unknown = [r for r in kept if r.entity is None and r.edge_entity is None]
    if unknown:  # curves OCCT made that no entity accounts for: not vouched for after a repair
        problems.append(StepProblem(name, None, "transfer", f"left out: {len(unknown)} curve(s)"
                                    " OpenCASCADE built that match no entity of the file"
                                    " (the file was repaired)"))
        kept = [r for r in kept if not (r.entity is None and r.edge_entity is None)]
    return kept


def _name_the_missing(name: str, model: StepModel, recs: list[StepCurve], bad: dict[int, str],
                      problems: list[StepProblem]) -> None:
    """In a file with problems: each 3-D B-spline curve entity that gave no curve and that no
    problem names yet (what used it may be the corrupted reference) becomes a problem."""
    named = {p.entity for p in problems} | set(bad) | {r.entity for r in recs}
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


# -- OCCT in this process ----------------------------------------------------------------
def _read_checked(src: Path, model: StepModel, text: str, bad: dict[int, str],
                  convert: bool) -> tuple[list[StepCurve] | None, list[StepProblem]]:
    """OCCT's reader on ``text`` (the file, or its repaired copy), the curves named; None
    when OCCT's parser failed on the file (its transfer may then crash: not here)."""
    if text is model.text:
        return _occt_read(src, src, model, bad, convert)
    folder = tempfile.mkdtemp(prefix="splinecad-step-")
    tmp = Path(folder) / "repaired.step"
    try:
        tmp.write_bytes(text.encode("latin-1"))
        return _occt_read(src, tmp, scan(text), bad, convert)
    finally:
        tmp.unlink(missing_ok=True)
        os.rmdir(folder)


def _occt_read(src: Path, file: Path, model: StepModel, bad: dict[int, str],
               convert: bool, isolated: bool = False
               ) -> tuple[list[StepCurve] | None, list[StepProblem]]:
    from OCP.IFSelect import IFSelect_ReturnStatus
    from OCP.STEPControl import STEPControl_Reader

    from .step import _quiet_messages

    name = str(src)
    problems: list[StepProblem] = []
    quiet = _quiet_messages()
    try:
        reader = STEPControl_Reader()
        status = reader.ReadFile(str(file))
        if status != IFSelect_ReturnStatus.IFSelect_RetDone:
            return [], [StepProblem(name, None, "occt", f"OpenCASCADE could not read the file"
                                                        f" ({status.name})")]
        omodel = reader.Model()
        ids = list(model.entities)
        if omodel.NbEntities() != len(ids):
            ids = []  # OCCT saw other records than the scan: no entity ids
        problems += _occt_fails(name, reader, ids)
        if problems and not isolated:
            # the scan passed, OCCT's parser did not: it keeps nulls for what it could not
            # read, which its transfer may dereference (SIGSEGV); only a child goes on
            return None, problems
        reader.TransferRoots()
        shape = reader.OneShape()
        from .occ import bspline_edges

        try:
            raw = [] if shape.IsNull() else bspline_edges(shape, convert=convert)
        except NonFiniteError as exc:
            return [], problems + [StepProblem(name, None, "value", str(exc))]
        recs = _named(name, reader, omodel, ids, model, raw, bad, problems)
    finally:
        quiet.close()
    return recs, problems


def _occt_fails(name: str, reader: Any, ids: list[int]) -> list[StepProblem]:
    """The failures OCCT's parser recorded (its ReadFile says done anyway)."""
    out: list[StepProblem] = []
    checks = reader.WS().ModelCheckList()
    if checks.IsEmpty(True):
        return out
    checks.Start()
    while checks.More():
        chk = checks.Value()
        num = checks.Number()
        eid = ids[num - 1] if 0 < num <= len(ids) else None
        for i in range(1, chk.NbFails() + 1):
            msg = chk.CFail(i, True)
            out.append(StepProblem(name, eid, "occt", f"OpenCASCADE's parser: {msg}"))
        checks.Next()
    return out


def _named(name: str, reader: Any, omodel: Any, ids: list[int], model: StepModel,
           raw: list[EdgeCurve], bad: dict[int, str],
           problems: list[StepProblem]) -> list[StepCurve]:
    """The records with their entities; placeholder curves dropped; missing curves reported."""
    from OCP.StepShape import StepShape_EdgeCurve
    from OCP.TopLoc import TopLoc_Location

    edges = edge_curves(model)
    own = owners(model)
    keys = _entity_curves(omodel, ids, model) if ids else {}
    loose = _scan_curves(model, bad)
    refs = model.referrers()
    tr = reader.WS().TransferReader()
    # OCP's handles compare and hash by the object they hold (Model.Number answers 0)
    edge_index = {omodel.Value(i): eid for i, eid in enumerate(ids, start=1)
                  if eid in edges}
    out = []
    seen: set[int] = set()
    for rec in raw:
        edge_id = None
        if edge_index:
            ent = tr.EntityFromShapeResult(rec.edge, 1)
            if ent is None:  # an instance in an assembly: the located copy of a part's edge
                ent = tr.EntityFromShapeResult(rec.edge.Located(TopLoc_Location()), 1)
            if isinstance(ent, StepShape_EdgeCurve):
                edge_id = edge_index.get(ent)
        ref = edges.get(edge_id) if edge_id is not None else None
        eid: int | None = None
        if rec.converted:
            pass
        elif ref is not None and ref.curve in model.entities \
                and model.entities[ref.curve].is_bspline_curve():
            eid = ref.curve  # the EDGE_CURVE says which entity its curve is
        else:
            same = _match(rec.curve, keys) or _match_loose(rec.curve, loose)
            seen.update(same)
            eid = same[0] if same else None
        if eid in bad or (ref is not None and ref.curve in bad):
            continue  # the placeholder of a bad entity
        if eid is not None:
            seen.add(eid)
        owner = own.get(edge_id) if edge_id is not None else None
        via = None
        if ref is not None and ref.via:
            via = " > ".join(ref.via)
        elif eid is not None and edge_id is None:
            via = _via(model, eid, refs)
        out.append(StepCurve(rec.curve, rec.edge, rec.first, rec.last, rec.reversed,
                             rec.converted, eid, edge_id,
                             None if ref is None else ref.same_sense,
                             None if owner is None else owner.solid,
                             None if owner is None else owner.product, name, via))
    expected: dict[int, str] = {}
    for ref in edges.values():
        if any(v.endswith(" PCURVE") for v in ref.via):
            continue  # OCCT computes the 3-D curve of a pcurve-only edge: not the 2-D entity
        expected.setdefault(ref.curve or 0, f"EDGE_CURVE #{ref.edge}")
    for c, holder in set_curves(model).items():
        e = model.entities.get(c)
        if e is not None and "B_SPLINE_CURVE_WITH_KNOTS" in e.parts:  # (matched by its data)
            expected.setdefault(c, f"{model.entities[holder].types[0]} #{holder}")
    for c, user in sorted(expected.items()):
        e = model.entities.get(c)
        if c in seen or c in bad or e is None or not e.is_bspline_curve():
            continue
        problems.append(StepProblem(name, c, "transfer", f"the B-spline curve of {user} did not"
                                    " come through OCCT's transfer", model.line_of(e.start)))
    return out


_CurveKey = tuple[int, bytes, bytes, int, bool]


def _curve_key(c: BSplineCurve) -> _CurveKey:
    w = b"" if c.weights is None else np.asarray(c.weights).tobytes()
    return (c.degree, np.asarray(c.knots).tobytes(), w, c.n_control, c.is_periodic)


def _entity_curves(omodel: Any, ids: list[int], model: StepModel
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


def _scan_curves(model: StepModel, bad: dict[int, str]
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


def _match_loose(c: BSplineCurve, loose: dict[_LooseKey, list[tuple[int, np.ndarray,
                                                                     np.ndarray | None]]]
                 ) -> list[int]:
    """The entities whose poles (and weights) are those of ``c``, exactly or up to one scale
    factor (the file's length unit): for the subtypes :func:`_entity_curves` leaves out."""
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
    return bool(np.allclose(q * (top / qt), pts, rtol=0, atol=1e-12 * top))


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


def _shape_of(pts: np.ndarray) -> np.ndarray:
    d = np.linalg.norm(pts - pts[0], axis=-1)
    top = float(d.max())
    return d / top if top > 0 else d


def _match(c: BSplineCurve, keys: dict[_CurveKey, list[tuple[int, np.ndarray]]]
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
    sig = _shape_of(pts)
    errs = [float(np.abs(_shape_of(q) - sig).max()) if q.shape == pts.shape else math.inf
            for _, q in cands]
    return [eid for (eid, _), e in zip(cands, errs) if e < 1e-9]


# -- OCCT in a child process -------------------------------------------------------------
_CHILD = """
import pickle, sys
sys.path[:0] = {paths!r}
from splinecad.step_read import _child_main
_child_main()
"""


def _read_isolated(src: Path, text: str, bad: dict[int, str], convert: bool,
                   timeout: float) -> tuple[list[StepCurve], list[StepProblem]]:
    """OCCT's reader in a child process with a time limit; curves come back without edges."""
    name = str(src)
    folder = tempfile.mkdtemp(prefix="splinecad-step-")
    tmp = Path(folder) / "input.step"
    try:
        tmp.write_bytes(text.encode("latin-1"))
        request = pickle.dumps((name, str(tmp), bad, convert))
        paths = [str(Path(__file__).resolve().parents[1])]
        try:
            res = subprocess.run([sys.executable, "-c", _CHILD.format(paths=paths)],
                                 input=request, capture_output=True, timeout=timeout)
        except subprocess.TimeoutExpired:
            return [], [StepProblem(name, None, "crash", f"OpenCASCADE's reader did not finish"
                                                         f" within {timeout:g} s")]
    finally:
        tmp.unlink(missing_ok=True)
        os.rmdir(folder)
    if res.returncode != 0:
        how = (f"signal {-res.returncode}" if res.returncode < 0
               else f"exit code {res.returncode}")
        tail = res.stderr.decode(errors="replace").strip().splitlines()[-1:]
        return [], [StepProblem(name, None, "crash",
                                f"OpenCASCADE's reader failed on this file ({how})"
                                + (f": {tail[0]}" if tail else ""))]
    recs, problems = pickle.loads(res.stdout)
    return recs, problems


def _child_main() -> None:
    """The child process: read the request from stdin, write the pickled answer to stdout."""
    name, file, bad, convert = pickle.loads(sys.stdin.buffer.read())
    sys.stdout.flush()
    out = os.fdopen(os.dup(1), "wb")
    os.dup2(2, 1)  # OCCT's own messages go to stderr, never into the pickle stream
    sys.stdout = sys.stderr
    text = Path(file).read_bytes()
    model = scan(text)
    recs, problems = _occt_read(Path(name), Path(file), model, bad, convert, isolated=True)
    recs = [dataclasses.replace(r, edge=None) for r in recs or []]
    out.write(pickle.dumps((recs, problems)))
    out.flush()
