"""Lossless STEP export and import of B-spline curves (through :mod:`splinecad.occ`).

OpenCASCADE's STEP writer prints reals with 12 significant digits and
truncates, so a plain STEP round trip moves knots, poles and weights by up to
~1e-12 relative.  :func:`write_step` with ``precision="exact"`` (the default)
prints them with 17 significant digits instead, so that reading the file back,
with :func:`read_step` or with OCCT's plain ``STEPControl_Reader``, gives the
same doubles bit for bit.

How: the shape is transferred with ``STEPControl_Writer`` as usual, then the
model is printed through ``StepData_StepWriter`` with its float format set to
``%.16E`` for magnitudes in [1e-98, 1e99) and ``%.15E`` outside (OCCT formats
each real into a 24-byte buffer: 17 digits with a three-digit exponent would
overflow it and abort the process), zero suppression off (it corrupts long
formats).  The few reals printed with 16 digits (magnitudes outside that range)
are then rewritten with 17 digits from the exact values of the curves written.

Closed curves: STEP's ``closed_curve`` flag is informative, but OCCT's reader
(``StepToGeom::MakeBSplineCurve``) makes every curve flagged closed (``.T.``
or ``.U.``) periodic with ``Geom_BSplineCurve::SetPeriodic``, which drops
poles, when its degree is above 1 and its ends meet within 1e-8 (absolute);
OCCT's writer sets the flag from ``IsClosed()``.  A clamped closed loop (or
any curve smaller than 1e-8) would come back periodic with fewer poles.
:func:`write_step` therefore writes the flag as the periodicity: ``.F.`` on the
curves of non-periodic edges, OCCT's flag on periodic ones.

Periodic curves: STEP has no periodic B-spline; OCCT writes a periodic curve
un-periodized (``BSplCLib::Unperiodize``, whose rational poles :func:`write_step`
puts back unrounded) and flagged closed, and its reader re-periodizes it bit
for bit.  When it would not (degree 1, or ends that meet only to more than
1e-8: large coordinates) and the seam multiplicity m > 1 (OCCT's un-periodized
form then has m - 1 fewer poles than splinecad's unwrapped arrays), the curve
is written as the open curve with splinecad's unwrapped arrays instead.  Such
curves read back open, with the arrays written, and :func:`read_step` turns
them back into closed splinecad curves when ``periodic=True`` (the default):
an open curve that is exactly the unwrapped form, splinecad's or OCCT's, of a
closed one.

Both readers thus return the knots, poles and weights written, bit for bit.
The one ambiguity: a non-periodic curve and a periodic one written to the same
file with the very same STEP data both keep OCCT's flag.

Examples
--------
>>> import tempfile, pathlib
>>> from splinecad import BSplineCurve, knots
>>> c = BSplineCurve([[0, 0, 0], [1 / 3, 2, 0], [3, 2, 1e-7], [4, 0, 0]],
...                  knots.clamped_uniform(4, 3), 3, weights=[1, 1 / 3, 1, 1])
>>> folder = pathlib.Path(tempfile.mkdtemp())
>>> path = write_step(c, folder / "curve.step")
>>> [rec.curve == c for rec in read_step(path)]
[True]

A clamped closed loop stays clamped (OCCT's default would make it periodic):

>>> loop = BSplineCurve([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [0, 0, 0]],
...                     knots.clamped_uniform(5, 3), 3)
>>> [(r.curve == loop, r.curve.is_periodic)
...  for r in read_step(write_step(loop, folder / "loop.step"))]
[(True, False)]
"""

from __future__ import annotations

import io
import os
import re
import tempfile
from collections.abc import Iterable
from pathlib import Path
from typing import Any, Literal

import numpy as np

from .bspline import BSplineCurve, FloatArray
from .errors import DomainError, InputTypeError, SplineError, StepError
from .occ import EdgeCurve, _edge_curve, bspline_edges
from .step_read import StepCurve, StepProblem, StepReadResult, read_step

__all__ = ["write_step", "read_step", "EdgeCurve", "StepCurve", "StepProblem", "StepReadResult"]

Precision = Literal["exact", "occt"]

# OCCT prints reals in [RANGE_LO, RANGE_HI) with RANGE_FORMAT, the rest with MAIN_FORMAT.
RANGE_LO, RANGE_HI = 1e-98, 1e99
RANGE_FORMAT, MAIN_FORMAT = "%.16E", "%.15E"
_MAIN_TOKEN = re.compile(rb"(?<![\w.#])[-+]?\d\.\d{15}E[-+]\d{2,3}(?![\w.])")

# a B-spline curve as OCCT's STEP writer stores it: degree, pole count, knots, multiplicities,
# pole coordinates, weights (as bytes: bit-exact comparison)
_Key = tuple[int, int, bytes, bytes, bytes, bytes]
# exact un-periodized pole coordinates (3 per pole) and weights
_Exact = tuple[list[float], "list[float] | None"]


def _key(degree: int, knots: list[float], mults: list[int], coords: list[float],
         weights: list[float] | None) -> _Key:
    return (degree, len(coords), np.array(knots, dtype=np.float64).tobytes(),
            np.array(mults, dtype=np.int64).tobytes(),
            np.array(coords, dtype=np.float64).tobytes(),
            b"" if weights is None else np.array(weights, dtype=np.float64).tobytes())


def _poles(geom: Any) -> _Exact:
    n = geom.NbPoles()
    coords = [x for i in range(1, n + 1) for x in geom.Pole(i).Coord()]
    return coords, [geom.Weight(i) for i in range(1, n + 1)] if geom.IsRational() else None


def _geom_key(geom: Any) -> tuple[_Key, _Exact | None]:
    """What OCCT's STEP writer stores for a Geom_BSplineCurve, and, for a periodic one,
    its exact un-periodized poles and weights (None for a non-periodic curve)."""
    exact: _Exact | None = None
    if geom.IsPeriodic():  # as GeomToStep_MakeBoundedCurve does
        geom, poles, weights = _unperiodized(geom)
        exact = (poles.ravel().tolist(), None if weights is None else weights.tolist())
    coords, wts = _poles(geom)
    nk = geom.NbKnots()
    key = _key(geom.Degree(), [geom.Knot(i) for i in range(1, nk + 1)],
               [geom.Multiplicity(i) for i in range(1, nk + 1)], coords, wts)
    return key, exact


def _entity_key(ent: Any, rational: bool) -> _Key:
    """The data of a STEP B_SPLINE_CURVE_WITH_KNOTS entity (possibly rational)."""
    coords = []
    for i in range(1, ent.NbControlPointsList() + 1):
        pt = ent.ControlPointsListValue(i)
        coords += [pt.CoordinatesValue(j) for j in range(1, pt.NbCoordinates() + 1)]
    nk = ent.NbKnots()
    weights = ([ent.WeightsDataValue(i) for i in range(1, ent.NbWeightsData() + 1)]
               if rational else None)
    return _key(ent.Degree(), [ent.KnotsValue(i) for i in range(1, nk + 1)],
                [ent.KnotMultiplicitiesValue(i) for i in range(1, nk + 1)], coords, weights)


def _reals(values: list[float]) -> Any:
    from OCP.TColStd import TColStd_HArray1OfReal

    arr = TColStd_HArray1OfReal(1, len(values))
    for i, v in enumerate(values, start=1):
        arr.SetValue(i, v)
    return arr


def _exact_periodicity(model: Any, sources: dict[_Key, list[_Exact | None]]) -> None:
    """Make the STEP curves of the edges say exactly what the edge curves are.

    OCCT's writer sets closed_curve from ``IsClosed()``, and its reader makes
    a curve flagged closed periodic when it can, dropping poles: a
    non-periodic edge curve gets closed_curve = .F.  A periodic one is written
    un-periodized, and its rational poles rounded: they get the exact values
    back.  Only entities that are, bit for bit, what the writer made of the
    edge curves (all of one kind) are changed; others, such as the pcurves of
    faces, are left as OCCT wrote them.
    """
    from OCP.StepData import StepData_Logical
    from OCP.StepGeom import (
        StepGeom_BSplineCurveWithKnots,
        StepGeom_BSplineCurveWithKnotsAndRationalBSplineCurve,
    )

    false = StepData_Logical.StepData_LFalse
    for i in range(1, model.NbEntities() + 1):
        ent = model.Value(i)
        rational = isinstance(ent, StepGeom_BSplineCurveWithKnotsAndRationalBSplineCurve)
        if not (rational or isinstance(ent, StepGeom_BSplineCurveWithKnots)):
            continue
        found = sources.get(_entity_key(ent, rational))
        if not found:
            continue
        if all(f is None for f in found):
            if ent.ClosedCurve() != false:
                ent.SetClosedCurve(false)
                if rational:  # the writer prints the plex's own flag; keep its parts alike
                    ent.BSplineCurveWithKnots().SetClosedCurve(false)
                    ent.RationalBSplineCurve().SetClosedCurve(false)
            continue
        exact = found[0]
        if exact is None or any(f != exact for f in found):
            continue  # periodic and non-periodic curves, or several, with the same data
        coords, weights = exact
        for k in range(ent.NbControlPointsList()):
            ent.ControlPointsListValue(k + 1).SetCoordinates(_reals(coords[3 * k: 3 * k + 3]))
        if rational and weights is not None:
            arr = _reals(weights)
            ent.SetWeightsData(arr)
            ent.RationalBSplineCurve().SetWeightsData(arr)


def _shapes(curves_or_shapes: Any) -> tuple[Any, list[float], dict[_Key, list[_Exact | None]]]:
    """A compound of everything to write, the exact reals of its B-spline curves, and
    these curves by their STEP data (see :func:`_geom_key`)."""
    from OCP.BRep import BRep_Builder
    from OCP.TopoDS import TopoDS_Compound, TopoDS_Shape

    from .occ import to_edge

    items = (list(curves_or_shapes)
             if isinstance(curves_or_shapes, Iterable)
             and not isinstance(curves_or_shapes, (str, bytes, BSplineCurve))
             and getattr(curves_or_shapes, "wrapped", None) is None
             else [curves_or_shapes])
    if not items:
        raise InputTypeError("curves_or_shapes is empty: nothing to write")
    builder = BRep_Builder()
    comp = TopoDS_Compound()
    builder.MakeCompound(comp)
    values: list[float] = []
    sources: dict[_Key, list[_Exact | None]] = {}
    for i, item in enumerate(items):
        if isinstance(item, BSplineCurve):
            _check_range(i, *item.domain)
            shape = to_edge(_step_form(item))
        else:
            shape = getattr(item, "wrapped", item)
            if not isinstance(shape, TopoDS_Shape) or shape.IsNull():
                raise InputTypeError(
                    f"curves_or_shapes[{i}] must be a BSplineCurve or a (non-null) OCCT,"
                    f" cadquery or build123d shape, got {type(item).__name__}"
                )
            for rec in bspline_edges(shape):
                _check_range(i, rec.first, rec.last, "an edge of ")
        builder.Add(comp, shape)
    for rec in bspline_edges(comp):
        c = rec.curve
        values += c.knots.tolist() + c.control_points.ravel().tolist()
        if c.weights is not None:
            values += c.weights.tolist()
        values += [rec.first, rec.last]
        key, exact = _geom_key(_edge_curve(rec.edge)[0])
        sources.setdefault(key, []).append(exact)
    return comp, values, sources


#: OCCT's ``Precision::PConfusion()``: its STEP reader drops an edge whose parameter range
#: (last - first, as computed in floating point) is shorter.
PCONFUSION = 1e-9


def _check_range(i: int, first: float, last: float, what: str = "") -> None:
    if not last - first >= PCONFUSION:
        raise DomainError(
            f"curves_or_shapes[{i}]: {what}the parameter range [{first!r}, {last!r}] is"
            f" {last - first:.3g} long, shorter than OpenCASCADE's parametric confusion"
            f" {PCONFUSION:g}: its STEP reader would drop the curve; reparametrize it (e.g."
            " scale its knots) before writing")


def _unperiodized(geom: Any) -> tuple[Any, FloatArray, FloatArray | None]:
    """OCCT's un-periodized copy of a periodic Geom_BSplineCurve (as its STEP writer makes
    it), with the exact poles and weights it should have: ``BSplCLib::Unperiodize``
    repeats the poles (pole k is pole (k - 1) % n + 1) but rounds rational ones
    (through P * w / w)."""
    n = geom.NbPoles()
    poles = np.array([geom.Pole(i).Coord() for i in range(1, n + 1)], dtype=np.float64)
    weights = (np.array([geom.Weight(i) for i in range(1, n + 1)], dtype=np.float64)
               if geom.IsRational() else None)
    work = geom.Copy()
    work.SetNotPeriodic()
    idx = np.arange(work.NbPoles()) % n
    return work, poles[idx], None if weights is None else weights[idx]


def _step_form(c: BSplineCurve) -> BSplineCurve:
    """The curve to hand OCCT's STEP writer for ``c``.

    A closed curve normally goes as it is: OCCT writes it un-periodized and its
    reader re-periodizes it, bit for bit.  The reader does so only for a degree
    above 1 and ends meeting within 1e-8 (absolute: not for large coordinates);
    otherwise it returns the un-periodized form, which for a seam multiplicity
    m > 1 has fewer poles than splinecad's unwrapped arrays.  Such a curve is
    written as the open curve with splinecad's unwrapped arrays instead (the same
    geometry over the same domain), which any reader returns bit for bit.
    """
    if not c.is_periodic:
        return c
    from OCP.Geom import Geom_BSplineCurve

    from .occ import to_occ

    geom = to_occ(c)
    work, poles, weights = _unperiodized(geom)
    if work.NbPoles() == c.n_control:
        return c  # m = 1: OCCT's un-periodized arrays are splinecad's unwrapped ones
    if c.degree > 1:
        nk = work.NbKnots()
        flat = np.repeat([work.Knot(i) for i in range(1, nk + 1)],
                         [work.Multiplicity(i) for i in range(1, nk + 1)])
        exact = to_occ(BSplineCurve(poles, flat, c.degree, weights=weights))
        assert isinstance(exact, Geom_BSplineCurve)
        if exact.IsClosed():  # the test of StepToGeom::MakeBSplineCurve
            return c
    return BSplineCurve(c.control_points, c.knots, c.degree, weights=c.weights)


def _exact_text(model: Any, values: list[float]) -> bytes:
    from OCP.StepData import StepData_StepWriter

    writer = StepData_StepWriter(model)
    fw = writer.FloatWriter()
    fw.SetFormat(MAIN_FORMAT)
    fw.SetFormatForRange(RANGE_FORMAT, RANGE_LO, RANGE_HI)
    fw.SetZeroSuppress(False)
    writer.SendModel(model.Protocol())
    buf = io.BytesIO()
    if not writer.Print(buf):
        raise StepError("OpenCASCADE's StepData_StepWriter failed to print the model")
    text = buf.getvalue()
    # reals outside [RANGE_LO, RANGE_HI) went out with 16 digits: restore 17 from the
    # exact values when exactly one of them prints as that token
    table: dict[bytes, set[float]] = {}
    for v in values:
        if v != 0.0 and not RANGE_LO <= abs(v) < RANGE_HI:
            table.setdefault((MAIN_FORMAT % v).encode(), set()).add(v)

    def fix(match: re.Match[bytes]) -> bytes:
        token = match.group(0)
        cands = table.get(token)
        if cands is None and token.startswith(b"+"):
            cands = table.get(token[1:])
        if cands is not None and len(cands) == 1:
            return (RANGE_FORMAT % next(iter(cands))).encode()
        return token

    text = _MAIN_TOKEN.sub(fix, text) if table else text
    return _exact_curve_reals(model, text)


def _exact_curve_reals(model: Any, text: bytes) -> bytes:
    """Every real of the B-spline curves and points, printed from the model's own doubles.

    The token table above cannot tell apart two values that print alike with 16 digits
    (two knots a few ulps apart near 1e220); here each real token of a
    ``CARTESIAN_POINT`` or ``B_SPLINE_CURVE_WITH_KNOTS`` (plain or rational) entity
    outside [RANGE_LO, RANGE_HI) is replaced, in order, by the 17-digit form of the value
    the model holds at that place (the writer numbers entity ``#i`` as the model's i-th).
    """
    from OCP.StepGeom import (
        StepGeom_BSplineCurveWithKnots,
        StepGeom_BSplineCurveWithKnotsAndRationalBSplineCurve,
        StepGeom_CartesianPoint,
    )

    from .step_syntax import _TOKEN, scan

    body = text.decode("latin-1")
    if not re.search(r"\d[eE][-+]?\d{3}|[eE]-99", body):
        return text  # every real is in [RANGE_LO, RANGE_HI): already exact
    parsed = scan(body)
    n = model.NbEntities()
    pieces = []
    pos = 0
    for eid, e in parsed.entities.items():
        if not 0 < eid <= n:
            continue
        if not ("CARTESIAN_POINT" in e.parts or "B_SPLINE_CURVE_WITH_KNOTS" in e.parts):
            continue
        ent = model.Value(eid)
        if isinstance(ent, StepGeom_CartesianPoint):
            values = [ent.CoordinatesValue(j) for j in range(1, ent.NbCoordinates() + 1)]
        elif isinstance(ent, (StepGeom_BSplineCurveWithKnots,
                              StepGeom_BSplineCurveWithKnotsAndRationalBSplineCurve)):
            values = [ent.KnotsValue(j) for j in range(1, ent.NbKnots() + 1)]
            if isinstance(ent, StepGeom_BSplineCurveWithKnotsAndRationalBSplineCurve):
                values += [ent.WeightsDataValue(j) for j in range(1, ent.NbWeightsData() + 1)]
        else:
            continue
        stmt = body[e.start:e.end]
        reals = [m for m in _TOKEN.finditer(stmt)
                 if m.group()[0] in "+-0123456789" and "." in m.group()]
        if len(reals) != len(values):
            continue
        for m, v in zip(reals, values):
            if v != 0.0 and not RANGE_LO <= abs(v) < RANGE_HI:
                pieces.append(body[pos: e.start + m.start()])
                pieces.append(RANGE_FORMAT % v)
                pos = e.start + m.end()
    if not pieces:
        return text
    pieces.append(body[pos:])
    return "".join(pieces).encode("latin-1")


def _step_units() -> tuple[str, str]:
    from OCP.Interface import Interface_Static

    return (Interface_Static.CVal_s("write.step.unit"),
            Interface_Static.CVal_s("xstep.cascade.unit"))


def write_step(curves_or_shapes: Any, path: str | os.PathLike[str], *,
               precision: Precision = "exact") -> Path:
    """Write curves and/or shapes to a STEP file, losslessly by default.

    Parameters
    ----------
    curves_or_shapes : BSplineCurve, shape, or an iterable of them
        splinecad curves become edges (2-D curves in the plane z = 0: they
        read back as 3-D curves); shapes may be OCCT ``TopoDS_Shape`` or
        cadquery / build123d objects (anything with a ``.wrapped`` shape).
    path : str or PathLike
        The file to write.  It is written to a temporary file in the same
        folder and then renamed, so a failure leaves no half-written file.
    precision : {"exact", "occt"}
        ``"exact"``: 17 significant digits (bit-exact round trip).
        ``"occt"``: OCCT's default writer (12 digits, truncated).

    Returns
    -------
    pathlib.Path
        The path written.

    Raises
    ------
    StepError
        The folder does not exist or is not writable, or OCCT fails.
    InputTypeError
        Something that is neither a curve nor a shape, or a ``path`` that is not a path.
    DomainError
        A curve (or a B-spline edge of a shape) whose parameter range is shorter
        than OCCT's parametric confusion (1e-9): OCCT's reader would drop it.
    """
    from OCP.IFSelect import IFSelect_ReturnStatus
    from OCP.Interface import Interface_Static
    from OCP.STEPControl import STEPControl_AsIs, STEPControl_Writer

    if precision not in ("exact", "occt"):
        raise SplineError(f"precision must be 'exact' or 'occt', got {precision!r}")
    if not isinstance(path, (str, os.PathLike)):
        raise InputTypeError(f"path must be a str or os.PathLike, got {type(path).__name__}")
    target = Path(path)
    folder = target.parent if str(target.parent) else Path(".")
    if not folder.is_dir():
        raise StepError(f"cannot write {str(target)!r}: folder {str(folder)!r} does not exist")
    if target.is_dir():
        raise StepError(f"cannot write {str(target)!r}: it is a folder")
    comp, values, sources = _shapes(curves_or_shapes)
    saved = _step_units()
    try:
        quiet = _quiet_messages()
        # no unit conversion: a factor of exactly 1 keeps every real bit for bit
        Interface_Static.SetCVal_s("write.step.unit", "MM")
        Interface_Static.SetCVal_s("xstep.cascade.unit", "MM")
        writer = STEPControl_Writer()
        status = writer.Transfer(comp, STEPControl_AsIs)
        if status != IFSelect_ReturnStatus.IFSelect_RetDone:
            raise StepError(f"OpenCASCADE could not transfer the shape to STEP: {status.name}")
        _exact_periodicity(writer.Model(), sources)
        try:
            fd, tmp = tempfile.mkstemp(dir=folder, prefix=f".{target.name}.", suffix=".tmp")
        except OSError as exc:
            raise StepError(f"cannot write into {str(folder)!r}: {exc}") from None
        try:
            if precision == "exact":
                with os.fdopen(fd, "wb") as fh:
                    fh.write(_exact_text(writer.Model(), values))
            else:
                os.close(fd)
                if writer.Write(tmp) != IFSelect_ReturnStatus.IFSelect_RetDone:
                    raise StepError(f"OpenCASCADE failed to write {tmp!r}")
            os.replace(tmp, target)
        except BaseException:
            if os.path.exists(tmp):
                os.unlink(tmp)
            raise
    finally:
        Interface_Static.SetCVal_s("write.step.unit", saved[0])
        Interface_Static.SetCVal_s("xstep.cascade.unit", saved[1])
        quiet.close()
    return target


class _QuietMessages:
    """Silence OCCT's transfer statistics on stdout (restored by ``close``)."""

    def __init__(self) -> None:
        from OCP.Message import Message, Message_Gravity

        printers = Message.DefaultMessenger_s().Printers()
        self._saved = []
        it = printers.cbegin() if hasattr(printers, "cbegin") else iter(printers)
        for printer in it:
            self._saved.append((printer, printer.GetTraceLevel()))
            printer.SetTraceLevel(Message_Gravity.Message_Fail)

    def close(self) -> None:
        for printer, level in self._saved:
            printer.SetTraceLevel(level)


def _quiet_messages() -> _QuietMessages:
    return _QuietMessages()


def _as_closed(c: BSplineCurve) -> BSplineCurve | None:
    """The closed curve whose unwrapped arrays, splinecad's or OCCT's, are exactly ``c``'s."""
    if c.is_periodic or c.is_clamped:
        return None
    return _from_unwrapped(c) or _from_occt_unperiodized(c)


def _from_unwrapped(c: BSplineCurve) -> BSplineCurve | None:
    """The closed curve whose splinecad unwrapped arrays are exactly ``c``'s."""
    p = c.degree
    n = c.n_control - p
    if n < p + 1:
        return None
    ctrl = c.control_points
    w = c.weights
    if not np.array_equal(ctrl[:p], ctrl[n:]):
        return None
    if w is not None and not np.array_equal(w[:p], w[n:]):
        return None
    k = c.knots
    m = int(np.count_nonzero(k[p:] == k[p]))
    if m > p:
        return None
    try:
        closed = BSplineCurve.closed(ctrl[:n], p, knots=k[p: p + n + m],
                                     weights=None if w is None else w[:n])
    except SplineError:
        return None
    same_w = w is None or (closed.weights is not None and np.array_equal(closed.weights, w))
    if np.array_equal(closed.knots, k) and np.array_equal(closed.control_points, ctrl) and same_w:
        return closed
    return None


def _from_occt_unperiodized(c: BSplineCurve) -> BSplineCurve | None:
    """The closed curve OCCT's STEP writer un-periodized into exactly ``c``'s arrays.

    The candidate is what ``Geom_BSplineCurve::SetPeriodic`` makes of ``c`` (the
    knots between the domain's ends, whose multiplicities become
    ``min(degree, max(both))``, and the first poles); it is accepted only when
    un-periodizing it again gives ``c``'s knots, poles and weights bit for bit.
    """
    from . import knots as _knots
    from .occ import to_occ

    p = c.degree
    distinct, mults = _knots.multiplicities(c.knots)
    first = int(np.argmax(np.cumsum(mults) >= p + 1))
    last = mults.size - 1 - int(np.argmax(np.cumsum(mults[::-1]) >= p + 1))
    if last <= first or c.dim not in (2, 3):
        return None
    cm = mults[first: last + 1].copy()
    cm[0] = cm[-1] = m = min(p, max(int(cm[0]), int(cm[-1])))
    nbp = int(cm.sum()) - m
    if not p + 1 <= nbp <= c.n_control:
        return None
    w = c.weights
    shift = m - 1  # OCCT's first pole is splinecad's P[m - 1] (see splinecad.occ)
    try:
        closed = BSplineCurve.closed(np.roll(c.control_points[:nbp], shift, axis=0), p,
                                     knots=np.repeat(distinct[first: last + 1], cm),
                                     weights=None if w is None else np.roll(w[:nbp], shift))
        work, poles, weights = _unperiodized(to_occ(closed))
    except SplineError:
        return None
    nk = work.NbKnots()
    flat = np.repeat([work.Knot(i) for i in range(1, nk + 1)],
                     [work.Multiplicity(i) for i in range(1, nk + 1)])
    same_w = (w is None and weights is None) or (
        w is not None and weights is not None and np.array_equal(w, weights))
    if (np.array_equal(flat, c.knots) and poles.shape[0] == c.n_control and same_w
            and np.array_equal(poles[:, : c.dim], c.control_points)):
        return closed
    return None
