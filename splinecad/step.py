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

Limit: OCCT's STEP reader re-parametrizes an open curve whose two ends meet
(within 1e-7, e.g. a clamped closed loop): it comes back unclamped with more
poles, the same geometry, but not the same arrays.  This happens in
``STEPControl_Reader`` itself, whatever wrote the file.

Periodic curves: STEP has no periodic B-spline; OCCT writes a closed curve
un-periodized, and it reads back as an open curve with the same geometry.
:func:`read_step` turns such curves back into closed splinecad curves when
``periodic=True`` (the default) and the open curve is exactly an unwrapped
periodic one.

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

from .bspline import BSplineCurve
from .errors import InputTypeError, NonFiniteError, SplineError, StepError, StepFileError
from .occ import EdgeCurve, bspline_edges

__all__ = ["write_step", "read_step", "EdgeCurve"]

Precision = Literal["exact", "occt"]

# OCCT prints reals in [RANGE_LO, RANGE_HI) with RANGE_FORMAT, the rest with MAIN_FORMAT.
RANGE_LO, RANGE_HI = 1e-98, 1e99
RANGE_FORMAT, MAIN_FORMAT = "%.16E", "%.15E"
_MAIN_TOKEN = re.compile(rb"(?<![\w.#])[-+]?\d\.\d{15}E[-+]\d{2,3}(?![\w.])")


def _shapes(curves_or_shapes: Any) -> tuple[Any, list[float]]:
    """A compound of everything to write, and the exact reals of its B-spline curves."""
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
    for i, item in enumerate(items):
        if isinstance(item, BSplineCurve):
            shape = to_edge(item)
        else:
            shape = getattr(item, "wrapped", item)
            if not isinstance(shape, TopoDS_Shape) or shape.IsNull():
                raise InputTypeError(
                    f"curves_or_shapes[{i}] must be a BSplineCurve or a (non-null) OCCT,"
                    f" cadquery or build123d shape, got {type(item).__name__}"
                )
        builder.Add(comp, shape)
    for rec in bspline_edges(comp):
        c = rec.curve
        values += c.knots.tolist() + c.control_points.ravel().tolist()
        if c.weights is not None:
            values += c.weights.tolist()
        values += [rec.first, rec.last]
    return comp, values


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

    return _MAIN_TOKEN.sub(fix, text) if table else text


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
        Something that is neither a curve nor a shape.
    """
    from OCP.IFSelect import IFSelect_ReturnStatus
    from OCP.Interface import Interface_Static
    from OCP.STEPControl import STEPControl_AsIs, STEPControl_Writer

    if precision not in ("exact", "occt"):
        raise SplineError(f"precision must be 'exact' or 'occt', got {precision!r}")
    target = Path(path)
    folder = target.parent if str(target.parent) else Path(".")
    if not folder.is_dir():
        raise StepError(f"cannot write {str(target)!r}: folder {str(folder)!r} does not exist")
    if target.is_dir():
        raise StepError(f"cannot write {str(target)!r}: it is a folder")
    comp, values = _shapes(curves_or_shapes)
    saved = _step_units()
    try:
        # no unit conversion: a factor of exactly 1 keeps every real bit for bit
        Interface_Static.SetCVal_s("write.step.unit", "MM")
        Interface_Static.SetCVal_s("xstep.cascade.unit", "MM")
        writer = STEPControl_Writer()
        status = writer.Transfer(comp, STEPControl_AsIs)
        if status != IFSelect_ReturnStatus.IFSelect_RetDone:
            raise StepError(f"OpenCASCADE could not transfer the shape to STEP: {status.name}")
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
    return target


def read_step(path: str | os.PathLike[str], *, periodic: bool = True,
              convert: bool = False) -> list[EdgeCurve]:
    """The B-spline curves of a STEP file, each with the edge it came from.

    Parameters
    ----------
    path : str or PathLike
    periodic : bool
        Turn curves that STEP stored un-periodized (see the module notes) back
        into closed splinecad curves.  ``False`` returns them as stored.
    convert : bool
        Also return edges on other curve types, converted to B-splines
        (see :func:`splinecad.occ.bspline_edges`).

    Returns
    -------
    list of EdgeCurve
        Empty when the file holds no B-spline edges.

    Raises
    ------
    StepFileError
        A missing, empty, truncated or malformed file, or one with NaN or
        infinite values in a B-spline curve.
    """
    from OCP.IFSelect import IFSelect_ReturnStatus
    from OCP.STEPControl import STEPControl_Reader

    src = Path(path)
    if not src.is_file():
        raise StepFileError(f"STEP file {str(src)!r} does not exist or is not a file")
    try:
        size = src.stat().st_size
        with open(src, "rb") as fh:
            head = fh.read(64)
    except OSError as exc:
        raise StepFileError(f"cannot read STEP file {str(src)!r}: {exc}") from None
    if size == 0:
        raise StepFileError(f"STEP file {str(src)!r} is empty")
    if not head.lstrip().upper().startswith(b"ISO-10303-21"):
        raise StepFileError(
            f"{str(src)!r} is not a STEP file: it does not start with ISO-10303-21"
        )
    reader = STEPControl_Reader()
    status = reader.ReadFile(str(src))
    if status != IFSelect_ReturnStatus.IFSelect_RetDone:
        raise StepFileError(
            f"OpenCASCADE could not parse STEP file {str(src)!r} ({status.name}): truncated"
            " or malformed"
        )
    if reader.TransferRoots() == 0:
        return []
    shape = reader.OneShape()
    if shape.IsNull():
        return []
    try:
        recs = bspline_edges(shape, convert=convert)
    except NonFiniteError as exc:
        raise StepFileError(f"STEP file {str(src)!r} holds a non-finite curve: {exc}") from None
    if periodic:
        recs = [_reperiodized(r) for r in recs]
    return recs


def _reperiodized(rec: EdgeCurve) -> EdgeCurve:
    """The closed curve an un-periodized STEP curve came from, when it is exactly one."""
    c = rec.curve
    closed = _as_closed(c)
    if closed is None:
        return rec
    return EdgeCurve(closed, rec.edge, rec.first, rec.last, rec.reversed, rec.converted)


def _as_closed(c: BSplineCurve) -> BSplineCurve | None:
    """The closed curve whose unwrapped arrays are exactly ``c``'s, if there is one."""
    if c.is_periodic or c.is_clamped:
        return None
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
