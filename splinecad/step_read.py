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
import os
import pickle
import subprocess
import sys
import tempfile
from collections import Counter
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

from .errors import NonFiniteError, SplineError, StepFileError
from .occ import EdgeCurve
from .step_damage import (
    _name_lost_pcurve_edges,
    _name_the_detached,
    _name_the_missing,
    _name_used_by_broken,
    _same_twice,
    _via,
    _without_repaired,
    _without_unknown,
)
from .step_graph import edge_curves, owners, set_curves
from .step_match import (
    FACES,
    FaceFinder,
    entity_curves,
    match,
    match_loose,
    occt_ids,
    scan_curves,
)
from .step_records import StepCurve, StepProblem
from .step_repair import plan_repairs
from .step_syntax import StepModel, check_bspline_curves, repaired_text, scan
from .step_types import check_types

__all__ = ["StepCurve", "StepProblem", "StepReadResult", "read_step", "DEFAULT_TIMEOUT"]

Errors = Literal["raise", "collect"]

#: Seconds OCCT's reader may take in the child process (files the scan could not clear).
DEFAULT_TIMEOUT = 120.0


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
    touched = plan.changed | plan.removed
    suspects = touched | set(bad) | {p.entity for p in problems if p.entity is not None
                                     and p.kind in ("syntax", "value", "reference", "occt")
                                     and (p.entity in model.entities
                                          or p.entity in model.broken)}
    suspects -= _same_twice(model)
    if suspects:
        recs = _without_repaired(name, model, recs, touched, problems, plan.edits, suspects)
    if problems:
        recs = _without_unknown(name, model, recs, problems)
        _name_the_detached(name, model, recs, problems)
        _name_used_by_broken(name, model, recs, problems)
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
        ids = occt_ids(model, omodel)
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
        recs = _named(name, reader, omodel, ids, model, raw, bad, problems, shape,
                      suspect=isolated or file != src or bool(problems))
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
        eid = ids[num - 1] if 0 < num <= len(ids) and ids[num - 1] >= 0 else None
        for i in range(1, chk.NbFails() + 1):
            msg = chk.CFail(i, True)
            out.append(StepProblem(name, eid, "occt", f"OpenCASCADE's parser: {msg}"))
        checks.Next()
    return out


def _named(name: str, reader: Any, omodel: Any, ids: list[int], model: StepModel,
           raw: list[EdgeCurve], bad: dict[int, str],
           problems: list[StepProblem], shape: Any = None,
           suspect: bool = False) -> list[StepCurve]:
    """The records with their entities; placeholder curves dropped; missing curves reported."""
    from OCP.StepShape import StepShape_EdgeCurve
    from OCP.TopAbs import TopAbs_FORWARD, TopAbs_REVERSED
    from OCP.TopLoc import TopLoc_Location

    edges = edge_curves(model)
    own = owners(model)
    set_curves_ = set_curves(model)
    keys = entity_curves(omodel, ids, model) if ids else {}
    loose = scan_curves(model, bad)
    refs = model.referrers()
    tr = reader.WS().TransferReader()
    # OCP's handles compare and hash by the object they hold (Model.Number answers 0)
    edge_index = {omodel.Value(i): eid for i, eid in enumerate(ids, start=1)
                  if eid in edges}
    out = []
    seen: set[int] = set()
    taken: Counter[int] = Counter()  # records given to each entity so far
    on_edges = {ref.curve for ref in edges.values()}
    faces = FaceFinder(model, omodel, ids, tr, shape) if ids and shape is not None else None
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
        made_from: int | None = None
        note: str | None = None
        if rec.converted:
            if ref is not None and ref.curve in model.entities:
                made_from = ref.curve
                note = f"converted from #{ref.curve} {model.entities[ref.curve].types[0]}"
        elif ref is not None and ref.curve in model.entities \
                and model.entities[ref.curve].is_bspline_curve():
            eid = ref.curve  # the EDGE_CURVE says which entity its curve is
        else:
            same = match(rec.curve, keys) or match_loose(rec.curve, loose)
            seen.update(same)
            # the file may hold the same curve twice (two faces' boundaries along one line):
            # each record goes to the entity with the fewest so far (the first of those), so
            # that N equal entities give N named records, not one entity N times; a curve of
            # an EDGE_CURVE gets its records through the edge, so it comes last
            # (an entity nothing in the scan uses, e.g. its user is malformed, comes after)
            eid = min(same, key=lambda c: (c in on_edges, c not in refs, taken[c])) \
                if same else None
        if eid in bad or (ref is not None and ref.curve in bad):
            continue  # the placeholder of a bad entity
        if edge_id is None and faces is not None and (eid is None or eid not in set_curves_):
            # an edge OCCT's healing made or rebuilt: name it by the faces it bounds
            edge_id, made, why = faces.account(rec, eid, edges)
            ref = edges.get(edge_id) if edge_id is not None else None
            if eid is None and not rec.converted:
                made_from = made
            note = why
        if eid is not None:
            seen.add(eid)
            taken[eid] += 1
        owner = own.get(edge_id) if edge_id is not None else None
        if owner is None and made_from is not None and faces is not None \
                and made_from in model.entities:  # a seam OCCT added: the face's solid
            owner = next((own[e] for e in sorted(faces.edges_in(made_from)) if e in own), None)
        via = note
        if via is None and ref is not None and ref.via:
            via = " > ".join(ref.via)
        elif via is None and eid is not None and edge_id is None:
            via = _via(model, eid, refs)
        edge, reversed_ = rec.edge, rec.reversed
        if ref is not None and ref.same_sense is not None and note is None:
            reversed_ = not ref.same_sense  # (not the orientation of its first face's use)
            if edge is not None:
                edge = edge.Oriented(TopAbs_REVERSED if reversed_ else TopAbs_FORWARD)
        out.append(StepCurve(rec.curve, edge, rec.first, rec.last, reversed_,
                             rec.converted, eid, edge_id,
                             None if ref is None else ref.same_sense,
                             None if owner is None else owner.solid,
                             None if owner is None else owner.product, name, via, made_from))
    if suspect and faces is not None:  # (what OCCT adds to a face, e.g. a seam, is lost too)
        for f in faces.missing():
            if any(t in model.entities[f].parts for t in FACES):
                problems.append(StepProblem(name, f, "transfer", f"{model.entities[f].types[0]}"
                                            " did not come through OCCT's transfer",
                                            model.line_of(model.entities[f].start)))
    expected: dict[int, str] = {}
    pcurve_only = {}
    for ref in edges.values():
        if any(v.endswith(" PCURVE") for v in ref.via):
            pcurve_only[ref.edge] = ref  # OCCT computes its 3-D curve: not the 2-D entity
            continue
        expected.setdefault(ref.curve or 0, f"EDGE_CURVE #{ref.edge}")
    if pcurve_only and edge_index and shape is not None:
        _name_lost_pcurve_edges(name, model, pcurve_only, out, tr, shape, edge_index, bad,
                                problems)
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
