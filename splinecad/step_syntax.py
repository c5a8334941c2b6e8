"""A pure-Python scanner and syntax checker for STEP files (ISO 10303-21), no CAD kernel.

OpenCASCADE's STEP parser reports success on files it could not parse (it
only logs "Incorrect Syntax"), turns corrupted reals into garbage, and some
one-character edits make its transfer crash the process.  :func:`scan` reads
the exchange structure first: the statements of the HEADER and DATA sections,
every entity instance ``#id = TYPE(...)`` (simple or complex) with its
parameters as Python values, and each problem with the entity it is in.
:func:`check_bspline_curves` then checks the B-spline curve entities the way
OCCT's ``Geom_BSplineCurve`` constructor would (degree, multiplicities, knot
order, counts, weights, finite values), so a bad entity is named before OCCT
sees it.

Parameters are parsed into: :class:`Ref` (``#12``), ``int``, ``float``,
:class:`Str` (``'text'``), :class:`Enum` (``.T.``), ``None`` (``$``),
:data:`DERIVED` (``*``), :class:`Typed` (``LENGTH_MEASURE(1.)``) and lists.

Examples
--------
>>> text = ("ISO-10303-21;\\nHEADER;\\nENDSEC;\\nDATA;\\n"
...         "#1=CARTESIAN_POINT('',(0.,1.5,2.));\\n#2=CARTESIAN_POINT('',(1.5.,0.));\\n"
...         "ENDSEC;\\nEND-ISO-10303-21;\\n")
>>> model = scan(text)
>>> model.entities[1].params("CARTESIAN_POINT")
[Str(''), [0.0, 1.5, 2.0]]
>>> [str(p) for p in model.problems]
["#2 (line 6): syntax: CARTESIAN_POINT: unexpected '.' after 1.5"]
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from typing import Any

__all__ = ["Ref", "Str", "Enum", "Typed", "DERIVED", "Entity", "Problem", "StepModel", "scan",
           "check_bspline_curves", "BSPLINE_TYPES", "MAX_DEGREE"]

#: OCCT's largest B-spline degree (``Geom_BSplineCurve::MaxDegree()``).
MAX_DEGREE = 25

#: Entity types that hold a B-spline curve (alone or as a part of a complex entity).
BSPLINE_TYPES = frozenset({"B_SPLINE_CURVE_WITH_KNOTS", "B_SPLINE_CURVE", "BEZIER_CURVE",
                           "UNIFORM_CURVE", "QUASI_UNIFORM_CURVE",
                           "RATIONAL_B_SPLINE_CURVE"})


class Ref(int):
    """An entity reference ``#n``."""

    def __repr__(self) -> str:
        return f"#{int(self)}"


class Str(str):
    """A STEP string (quotes removed, ``''`` undoubled)."""

    def __repr__(self) -> str:
        return f"Str({str.__repr__(self)})"


class Enum(str):
    """An enumeration value such as ``.T.`` (stored without the dots)."""

    def __repr__(self) -> str:
        return f".{str(self)}."


class _Derived:
    def __repr__(self) -> str:
        return "*"


#: The derived-value marker ``*``.
DERIVED = _Derived()


@dataclass(frozen=True)
class Typed:
    """A typed parameter such as ``LENGTH_MEASURE(1.)``."""

    name: str
    args: list[Any]


@dataclass
class Entity:
    """One entity instance of the DATA section."""

    id: int
    parts: dict[str, list[Any]]   #: type name -> parameters (one item unless complex)
    refs: list[int]               #: every entity referenced, in order
    start: int                    #: offset of the statement in the text
    end: int                      #: offset just after its ';'

    @property
    def types(self) -> tuple[str, ...]:
        return tuple(self.parts)

    @property
    def complex(self) -> bool:
        return len(self.parts) > 1

    def params(self, name: str) -> list[Any]:
        """The parameters of the part ``name`` (KeyError if the entity has no such part)."""
        return self.parts[name]

    def is_bspline_curve(self) -> bool:
        return any(t in BSPLINE_TYPES for t in self.parts)


@dataclass(frozen=True)
class Problem:
    """Something wrong in a file: the entity (None for the file's structure) and why."""

    entity: int | None
    kind: str         #: "syntax", "value", "reference", "bspline", "structure"
    reason: str
    line: int | None = None

    def __str__(self) -> str:
        where = "file" if self.entity is None else f"#{self.entity}"
        if self.line is not None:
            where += f" (line {self.line})"
        return f"{where}: {self.kind}: {self.reason}"


@dataclass
class StepModel:
    """The result of :func:`scan`: entities by id, problems, and the text scanned."""

    text: str
    entities: dict[int, Entity] = field(default_factory=dict)
    problems: list[Problem] = field(default_factory=list)
    broken: dict[int, tuple[int, int, str]] = field(default_factory=dict)
    """Entities whose statement could not be parsed: id -> (start, end, type name or '')."""
    duplicates: list[tuple[int, int, int]] = field(default_factory=list)
    """Second (third, ...) definitions of an id: (id, start, end); the first one counts."""
    last_end: int | None = None
    """The end offset of the DATA section's last complete statement."""
    data_end: int | None = None
    """The end offset of the DATA section's ENDSEC (None: a truncated file)."""
    ended: bool = False
    """END-ISO-10303-21 was seen."""

    def line_of(self, offset: int) -> int:
        """The line number of the first non-blank character at or after ``offset``."""
        text = self.text
        while offset < len(text) and text[offset] in " \t\r\n":
            offset += 1
        return text.count("\n", 0, offset) + 1

    def add(self, entity: int | None, kind: str, reason: str, offset: int | None = None) -> None:
        line = None if offset is None else self.line_of(offset)
        self.problems.append(Problem(entity, kind, reason, line))

    def of_type(self, name: str) -> list[Entity]:
        return [e for e in self.entities.values() if name in e.parts]

    def referrers(self) -> dict[int, list[int]]:
        """For each entity id, the ids of the entities that reference it."""
        out: dict[int, list[int]] = {}
        for e in self.entities.values():
            for r in e.refs:
                out.setdefault(r, []).append(e.id)
        return out


# -- statements --------------------------------------------------------------------------
_SPECIAL = re.compile(r"[;'/]")
_HEAD = re.compile(r"\s*#(\d+)\s*=\s*")
_TOKEN = re.compile(r"'(?:[^']|'')*'|#\d+|[+-]?\d+\.\d*(?:[eE][+-]?\d+)?|[+-]?\d+"
                    r"|\.[A-Za-z_][A-Za-z0-9_]*\.|!?[A-Za-z_][A-Za-z0-9_]*|\"[0-9A-Fa-f]*\""
                    r"|[(),$*]|\S")
_COMMENT = re.compile(r"/\*.*?\*/", re.S)
_KEYWORD = re.compile(r"\s*([A-Za-z_][A-Za-z0-9_-]*)\s*")


def _statements(text: str, start: int, model: StepModel) -> list[tuple[int, int]]:
    """(start, end) of each ';'-terminated statement from ``start``; strings and comments
    may hold ';'.  An unterminated string, comment or statement is reported."""
    out = []
    pos = stmt = start
    n = len(text)
    while pos < n:
        m = _SPECIAL.search(text, pos)
        if m is None:
            break
        ch = m.group()
        at = m.start()
        if ch == ";":
            out.append((stmt, at + 1))
            pos = stmt = at + 1
        elif ch == "'":
            j = at + 1
            while True:
                j = text.find("'", j)
                if j < 0:
                    model.add(_label(text, stmt), "syntax", "unterminated string", at)
                    return out
                if text.startswith("''", j):
                    j += 2
                    continue
                break
            pos = j + 1
        elif text.startswith("/*", at):
            j = text.find("*/", at + 2)
            if j < 0:
                model.add(_label(text, stmt), "syntax", "unterminated comment", at)
                return out
            pos = j + 2
        else:
            pos = at + 1
    if text[stmt:].strip():
        model.add(_label(text, stmt), "syntax", "the file ends inside a statement (truncated?)",
                  stmt)
    return out


def _label(text: str, start: int) -> int | None:
    m = _HEAD.match(text, start)
    return int(m.group(1)) if m else None


class _Syntax(Exception):
    pass


def _parse_params(tokens: list[str], i: int, refs: list[int]) -> tuple[list[Any], int]:
    """Parse ``( ... )`` starting at tokens[i] == '('; returns (values, index after ')')."""
    out: list[Any] = []
    i += 1
    n = len(tokens)
    expect_value = True
    while i < n:
        tok = tokens[i]
        c = tok[0]
        if c == ")":
            if expect_value and out:
                raise _Syntax("a value is missing before ')'")
            return out, i + 1
        if c == ",":
            if expect_value:
                raise _Syntax("a value is missing before ','")
            expect_value = True
            i += 1
            continue
        if not expect_value:
            prev = tokens[i - 1]
            raise _Syntax(f"unexpected {tok!r} after {prev}")
        value: Any
        if c == "(":
            value, i = _parse_params(tokens, i, refs)
        elif c == "#":
            if len(tok) == 1:
                raise _Syntax("'#' without an entity number")
            value = Ref(tok[1:])
            refs.append(int(value))
            i += 1
        elif c == "'":
            value = Str(tok[1:-1].replace("''", "'"))
            i += 1
        elif c.isdigit() or c in "+-":
            if len(tok) == 1 and not c.isdigit():
                raise _Syntax(f"unexpected {tok!r}")
            if "." in tok:
                value = float(tok)
                if not math.isfinite(value):
                    raise _NonFinite(tok)
            else:
                value = int(tok)
            i += 1
        elif c == "." and len(tok) > 2 and tok[-1] == ".":
            value = Enum(tok[1:-1].upper())
            i += 1
        elif c.isalpha() or c == "_" or c == "!":
            if i + 1 >= n or tokens[i + 1] != "(":
                if tok.upper() in _NON_FINITE_WORDS:
                    raise _NonFinite(tok)
                raise _Syntax(f"unexpected word {tok!r}")
            args, i = _parse_params(tokens, i + 1, refs)
            value = Typed(tok.upper(), args)
        elif c == "$":
            value = None
            i += 1
        elif c == "*":
            value = DERIVED
            i += 1
        elif c == '"':
            value = tok
            i += 1
        else:
            prev = tokens[i - 1] if i else ""
            raise _Syntax(f"unexpected {tok!r}" + (f" after {prev}" if prev else ""))
        out.append(value)
        expect_value = False
    raise _Syntax("unbalanced parentheses: a ')' is missing")


class _NonFinite(_Syntax):
    pass


_NON_FINITE_WORDS = frozenset({"NAN", "INF", "INFINITY", "NANQ", "NANS"})


def _parse_entity(text: str, start: int, end: int, model: StepModel) -> None:
    stmt = text[start:end]
    if "/*" in stmt:
        stmt = _COMMENT.sub(" ", stmt)
    m = _HEAD.match(stmt)
    if m is None:
        model.add(None, "syntax", f"not an entity instance: {stmt.strip()[:60]!r}", start)
        return
    eid = int(m.group(1))
    body = stmt[m.end(): -1]
    kw = _KEYWORD.match(body)
    kind = kw.group(1).upper() if kw else ""
    if eid in model.entities or eid in model.broken:
        model.add(eid, "syntax", f"#{eid} is defined twice", start)
        model.duplicates.append((eid, start, end))
        return
    tokens = _TOKEN.findall(body)
    refs: list[int] = []
    parts: dict[str, list[Any]] = {}
    try:
        if not tokens:
            raise _Syntax("empty entity")
        if tokens[0] == "(":  # complex entity: (A(...) B(...) ...)
            i = 1
            while i < len(tokens) and tokens[i] != ")":
                name = tokens[i]
                if not (name[0].isalpha() or name[0] == "_") or i + 1 >= len(tokens) \
                        or tokens[i + 1] != "(":
                    raise _Syntax(f"unexpected {name!r} in a complex entity")
                vals, i = _parse_params(tokens, i + 1, refs)
                parts[name.upper()] = vals
            if i >= len(tokens):
                raise _Syntax("unbalanced parentheses in a complex entity")
            i += 1
            if not parts:
                raise _Syntax("empty complex entity")
        else:
            name = tokens[0]
            if not (name[0].isalpha() or name[0] == "_") or len(tokens) < 2 or tokens[1] != "(":
                raise _Syntax(f"expected TYPE(...), got {name!r}")
            vals, i = _parse_params(tokens, 1, refs)
            parts[name.upper()] = vals
        if i != len(tokens):
            raise _Syntax(f"unexpected {tokens[i]!r} after the parameter list")
    except _NonFinite as exc:
        model.broken[eid] = (start, end, kind)
        model.add(eid, "value", f"{kind} holds {exc.args[0]}, which is not a finite number",
                  start)
        return
    except _Syntax as exc:
        model.broken[eid] = (start, end, kind)
        model.add(eid, "syntax", f"{kind or 'entity'}: {exc.args[0]}", start)
        return
    except (ValueError, IndexError, RecursionError) as exc:  # never let a bad file escape
        model.broken[eid] = (start, end, kind)
        model.add(eid, "syntax", f"{kind or 'entity'}: cannot be parsed ({exc})", start)
        return
    model.entities[eid] = Entity(eid, parts, refs, start, end)


_SECTION = re.compile(r"\s*([A-Za-z][A-Za-z0-9_-]*)\s*(?:\(|;)")


def scan(text: str | bytes) -> StepModel:
    """Scan a STEP exchange structure: entities, their parameters, and every problem.

    Never raises on bad input (every problem is in ``problems``); linear in the
    size of the text.
    """
    if isinstance(text, bytes):
        text = text.decode("latin-1")
    model = StepModel(text)
    head = text.lstrip()[:12].upper()
    if head != "ISO-10303-21":
        model.add(None, "structure", "the file does not start with ISO-10303-21")
        return model
    stmts = _statements(text, text.index(text.lstrip()[:1]), model)
    section = ""
    seen_end = seen_data = False
    for start, end in stmts:
        if seen_end:
            if text[start:end].strip(" \t\r\n;"):
                model.add(None, "structure", "statements after END-ISO-10303-21", start)
            break
        m = _SECTION.match(text, start, end)
        word = m.group(1).upper() if m else ""
        if section == "DATA":
            if word == "ENDSEC":
                section = ""
                model.data_end = end
            else:
                _parse_entity(text, start, end, model)
                model.last_end = end
            continue
        if word in ("HEADER", "DATA") and text[start:end].strip().upper().startswith(word):
            if word == "DATA":
                seen_data = True
            section = word
        elif word == "ENDSEC":
            section = ""
        elif word == "END-ISO-10303-21":
            seen_end = model.ended = True
        elif word == "ISO-10303-21" or section == "HEADER":
            pass
        else:
            model.add(_label(text, start), "syntax",
                      f"statement outside a section: {text[start:end].strip()[:60]!r}", start)
    if not seen_data:
        model.add(None, "structure", "no DATA section")
    elif section == "DATA":
        model.add(None, "structure", "the DATA section has no ENDSEC (truncated?): "
                  + _last_complete(model))
    if not seen_end:
        model.add(None, "structure", "no END-ISO-10303-21 (truncated?): the file ends at"
                  f" offset {len(text)} (line {text.count(chr(10), 0, len(text)) + 1})")
    _check_references(model)
    return model


def _last_complete(model: StepModel) -> str:
    """Where a truncated DATA section stops: its last complete statement and the end."""
    text = model.text
    end = f"the file ends at offset {len(text)} (line {text.count(chr(10)) + 1})"
    if model.last_end is None:
        return f"no complete statement in it; {end}"
    last = max((e for e in model.entities.values() if e.end == model.last_end),
               key=lambda e: e.start, default=None)
    what = (f"#{last.id} {last.types[0]}" if last is not None
            else "the statement")
    return (f"the last complete statement is {what} (ending at offset {model.last_end},"
            f" line {model.line_of(max(model.last_end - 1, 0))}); {end}")


def _check_references(model: StepModel) -> None:
    known = model.entities.keys() | model.broken.keys()
    for e in model.entities.values():
        missing = sorted({r for r in e.refs if r not in known})
        if missing:
            names = ", ".join(f"#{r}" for r in missing[:5])
            model.add(e.id, "reference", f"{e.types[0]} refers to {names}, not defined in"
                      " the file", e.start)


# -- B-spline curve entities -------------------------------------------------------------
@dataclass(frozen=True)
class BSplineData:
    """The data of a B-spline curve entity as the file gives it (knots None when implied:
    uniform, quasi-uniform and Bezier curves)."""

    entity: int
    degree: int
    poles: list[tuple[float, ...]]
    pole_ids: list[int]
    multiplicities: list[int] | None
    knots: list[float] | None
    weights: list[float] | None
    closed: str
    form: str

    @property
    def dim(self) -> int:
        return len(self.poles[0]) if self.poles else 0


def _is_number(v: Any) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, (Ref, bool))


def _numbers(v: Any, what: str, integer: bool = False) -> list[Any]:
    if not isinstance(v, list):
        raise _Syntax(f"{what} is not a list: {v!r}")
    for i, x in enumerate(v):
        if integer and not (isinstance(x, int) and not isinstance(x, Ref)):
            raise _Syntax(f"{what}[{i}] = {x!r} is not an integer")
        if not _is_number(x):
            raise _Syntax(f"{what}[{i}] = {x!r} is not a number")
    return [int(x) if integer else float(x) for x in v]


def _curve_parts(e: Entity) -> tuple[list[Any], list[Any] | None, list[Any] | None]:
    """(degree, control points, form, closed, self-intersect), (mults, knots, spec) or None,
    (weights) or None: the B-spline parameters whether the entity is simple or complex."""
    p = e.parts
    if not e.complex:
        (name, vals), = p.items()
        base = vals[1:6]
        if len(vals) < 6:
            raise _Syntax(f"{name} has {len(vals)} parameters, expected at least 6")
        if name == "B_SPLINE_CURVE_WITH_KNOTS":
            if len(vals) != 9:
                raise _Syntax(f"{name} has {len(vals)} parameters, expected 9")
            return base, vals[6:9], None
        if name == "RATIONAL_B_SPLINE_CURVE":
            if len(vals) != 7:
                raise _Syntax(f"{name} has {len(vals)} parameters, expected 7")
            return base, None, vals[6:7]
        if len(vals) != 6:
            raise _Syntax(f"{name} has {len(vals)} parameters, expected 6")
        return base, None, None
    if "B_SPLINE_CURVE" not in p:
        raise _Syntax("complex entity with a B-spline part but no B_SPLINE_CURVE part")
    base = p["B_SPLINE_CURVE"]
    if len(base) != 5:
        raise _Syntax(f"B_SPLINE_CURVE has {len(base)} parameters, expected 5")
    knots = p.get("B_SPLINE_CURVE_WITH_KNOTS")
    if knots is not None and len(knots) != 3:
        raise _Syntax(f"B_SPLINE_CURVE_WITH_KNOTS has {len(knots)} parameters, expected 3")
    weights = p.get("RATIONAL_B_SPLINE_CURVE")
    if weights is not None and len(weights) != 1:
        raise _Syntax(f"RATIONAL_B_SPLINE_CURVE has {len(weights)} parameters, expected 1")
    return base, knots, weights


def bspline_data(model: StepModel, e: Entity) -> BSplineData:
    """The B-spline data of entity ``e``; raises ValueError with the reason when the
    entity is not a valid curve (what OCCT's Geom_BSplineCurve would refuse)."""
    try:
        base, kn, wt = _curve_parts(e)
    except _Syntax as exc:
        raise ValueError(str(exc)) from None
    degree, cps, form, closed = base[0], base[1], base[2], base[3]
    if not (isinstance(degree, int) and not isinstance(degree, Ref)):
        raise ValueError(f"the degree {degree!r} is not an integer")
    if not 1 <= degree <= MAX_DEGREE:
        raise ValueError(f"degree {degree} is outside 1..{MAX_DEGREE}")
    if not isinstance(cps, list) or not all(isinstance(r, Ref) for r in cps):
        raise ValueError("the control points are not a list of entity references")
    poles: list[tuple[float, ...]] = []
    for k, r in enumerate(cps):
        pt = model.entities.get(int(r))
        if pt is None:
            why = "is malformed" if int(r) in model.broken else "is not defined"
            raise ValueError(f"control point {k} (#{int(r)}) {why}")
        if "CARTESIAN_POINT" not in pt.parts:
            raise ValueError(f"control point {k} (#{int(r)}) is a {pt.types[0]}, not a"
                             " CARTESIAN_POINT")
        vals = pt.parts["CARTESIAN_POINT"]
        try:
            xyz = _numbers(vals[-1] if vals else None, f"the coordinates of #{int(r)}")
        except _Syntax as exc:
            raise ValueError(str(exc)) from None
        if len(xyz) not in (2, 3):
            raise ValueError(f"control point #{int(r)} has {len(xyz)} coordinates")
        poles.append(tuple(xyz))
    n = len(poles)
    if n < 2:
        raise ValueError(f"{n} control point(s), at least 2 needed")
    if len({len(q) for q in poles}) != 1:
        raise ValueError("control points of different dimensions")
    mults = knots = None
    try:
        if kn is not None:
            mults = _numbers(kn[0], "the knot multiplicities", integer=True)
            knots = _numbers(kn[1], "the knots")
        weights = None if wt is None else _numbers(wt[0], "the weights")
    except _Syntax as exc:
        raise ValueError(str(exc)) from None
    if mults is not None and knots is not None:
        _check_knots(degree, n, mults, knots)
    if weights is not None:
        if len(weights) != n:
            raise ValueError(f"{len(weights)} weights for {n} control points")
        bad = [i for i, w in enumerate(weights) if not w > 0]
        if bad:
            raise ValueError(f"weight {bad[0]} = {weights[bad[0]]!r} is not positive")
    return BSplineData(e.id, degree, poles, [int(r) for r in cps], mults, knots, weights,
                       str(closed), str(form))


def _check_knots(p: int, n: int, mults: list[int], knots: list[float]) -> None:
    if len(mults) != len(knots):
        raise ValueError(f"{len(knots)} knots but {len(mults)} multiplicities")
    if len(knots) < 2:
        raise ValueError(f"{len(knots)} distinct knot(s), at least 2 needed")
    for i in range(len(knots) - 1):
        a, b = knots[i], knots[i + 1]
        if not b - a > _epsilon(a):
            rel = "equal to" if a == b else "less than" if b < a else "one ulp from"
            raise ValueError(f"knots must increase: knots[{i + 1}] = {b!r} is {rel}"
                             f" knots[{i}] = {a!r}")
    for i, m in enumerate(mults):
        cap = p + 1 if i in (0, len(mults) - 1) else p
        if not 1 <= m <= cap:
            where = "end" if cap == p + 1 else "interior"
            raise ValueError(f"multiplicity {m} of knot {i} ({knots[i]!r}) is outside 1..{cap}"
                             f" (an {where} knot of a degree {p} curve)")
    if sum(mults) != n + p + 1:
        raise ValueError(f"the multiplicities add up to {sum(mults)}, but {n} control points"
                         f" of degree {p} need {n + p + 1}")


def _epsilon(x: float) -> float:
    """OCCT's Epsilon(|x|): the gap to the next double above |x|."""
    ax = abs(x)
    return math.nextafter(ax, math.inf) - ax


def check_bspline_curves(model: StepModel) -> dict[int, str]:
    """Check every B-spline curve entity; returns {entity id: reason} for the bad ones
    (also added to ``model.problems``), including those whose statement is broken."""
    bad: dict[int, str] = {}
    for eid, (start, _end, kind) in model.broken.items():
        if kind in BSPLINE_TYPES or (kind == "" and "B_SPLINE_CURVE" in
                                     model.text[start:_end]):
            bad[eid] = "the entity is malformed (see its syntax error)"
    for e in model.entities.values():
        if not e.is_bspline_curve():
            continue
        try:
            bspline_data(model, e)
        except ValueError as exc:
            bad[e.id] = str(exc)
            model.add(e.id, "bspline", f"{_type_label(e)}: {exc}", e.start)
    return bad


def _type_label(e: Entity) -> str:
    if not e.complex:
        return e.types[0]
    return "(" + " ".join(t for t in e.types if t in BSPLINE_TYPES) + ")"


#: The end knot of a placeholder curve (a value no real file uses, so the reader can tell).
PLACEHOLDER_KNOT = 0.31830988618379069


def repaired_text(model: StepModel, bad: dict[int, str], edits: dict[int, str] | None = None,
                  extra: list[str] | None = None, next_id: int = 0) -> tuple[str, set[int]]:
    """The text with each bad B-spline curve entity replaced by a valid degree-1 curve on two
    new points, and the broken entities that only bad ones use left out, so that one bad
    entity does not stop OCCT's transfer of the rest; and the ids so handled.  The reader
    drops the edges on such a placeholder.  ``edits`` (entity id -> new statement, "" to
    remove it) and ``extra`` (new statements) come from
    :func:`splinecad.step_repair.plan_repairs`; new ids start at ``next_id`` or after the
    largest.  The entities keep their order (the new ones go at the end of the DATA
    section)."""
    edits = {k: v for k, v in (edits or {}).items() if k not in bad}
    extra = list(extra or [])
    # a truncated file: its complete statements, closed (OCCT's reader refuses the rest)
    cut = model.last_end is not None and (model.data_end is None or not model.ended)
    if not bad and not model.broken and not edits and not extra and not model.duplicates \
            and not cut:
        return model.text, set()
    refs = model.referrers()
    drop = {eid for eid in model.broken if eid not in bad
            and all(r in bad for r in refs.get(eid, []))}
    if not bad and not drop and not edits and not extra and not model.duplicates and not cut:
        return model.text, set()
    next_id = max([*model.entities, *model.broken, next_id - 1, 0]) + 1
    spans = []
    for eid in [*bad, *drop, *edits]:
        e = model.entities.get(eid)
        span = (e.start, e.end) if e is not None else model.broken[eid][:2]
        spans.append((span[0], span[1], eid))
    # a second definition of an id goes (OCCT would keep one of the two, unsaid which)
    spans += [(start, end, -1) for _, start, end in model.duplicates]
    pieces = []
    pos = 0
    for start, end, eid in sorted(spans):
        pieces.append(model.text[pos:start])
        pos = end
        if eid in drop or eid < 0:
            continue
        if eid in edits:
            if edits[eid]:
                pieces.append("\n" + edits[eid])
            continue
        two_d = any("DEFINITIONAL_REPRESENTATION" in model.entities[r].parts
                    or "PCURVE" in model.entities[r].parts
                    for r in refs.get(eid, []) if r in model.entities)
        zero, one = ("0.,0.", "1.,0.") if two_d else ("0.,0.,0.", "1.,0.,0.")
        a, b = next_id, next_id + 1
        next_id += 2
        extra.append(f"#{a}=CARTESIAN_POINT('',({zero}));\n#{b}=CARTESIAN_POINT('',({one}));")
        pieces.append(f"\n#{eid}=B_SPLINE_CURVE_WITH_KNOTS('',1,(#{a},#{b}),.UNSPECIFIED.,.F.,"
                      f".F.,(2,2),(0.,{PLACEHOLDER_KNOT!r}),.UNSPECIFIED.);")
    tail = model.text[pos:]
    if cut and model.data_end is None:
        assert model.last_end is not None
        tail = model.text[pos:max(pos, model.last_end)] + "\nENDSEC;\nEND-ISO-10303-21;\n"
    elif cut:
        assert model.data_end is not None
        tail = model.text[pos:max(pos, model.data_end)] + "\nEND-ISO-10303-21;\n"
    m = re.search(r"(?m)^\s*ENDSEC\s*;", tail)
    at = m.start() if m is not None else len(tail)
    added = "".join(x + "\n" for x in extra)
    pieces.append(tail[:at] + "\n" + added + tail[at:])
    return "".join(pieces), set(bad) | drop | set(edits) | {d[0] for d in model.duplicates}
