"""Making a STEP file with wrongly typed references safe for OpenCASCADE's transfer.

:func:`splinecad.step_types.check_types` names each reference of the wrong type; with
``read_step(errors="collect")`` the rest of the file must still come through, and OCCT
must never see the bad reference (it keeps a null in its place and may dereference it).
:func:`plan_repairs` decides, per problem:

- an OPTIONAL attribute is left out (``$``);
- a reference whose type has a neutral stand-in (a point, direction, vector, placement,
  vertex, curve or surface) is pointed at a new stand-in entity (the origin, a unit
  direction, a ``LINE``, a ``PLANE``);
- any other list item (a face bound, an oriented edge, a face, a pcurve) is removed from
  its list;
- otherwise the entity itself is removed, and so is every entity that needs it, up to the
  first list it is an item of.

The entities changed or removed are returned, so that the reader leaves out the edges
that depend on them (their curve may be exact, their range or vertices are not) and names
them.

Examples
--------
>>> from splinecad.step_syntax import scan
>>> from splinecad.step_types import check_types
>>> m = scan("ISO-10303-21;HEADER;ENDSEC;DATA;#1=CARTESIAN_POINT('',(0.,0.,0.));"
...          "#2=DIRECTION('',(1.,0.,0.));#3=VECTOR('',#2,1.);#4=LINE('',#1,#1);"
...          "ENDSEC;END-ISO-10303-21;")
>>> plan = plan_repairs(m, check_types(m), next_id=5)
>>> plan.edits[4]
"#4=LINE('',#1,#6);"
>>> plan.extra
["#5=DIRECTION('',(0.,0.,1.));", "#6=VECTOR('',#5,1.);"]
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from .step_syntax import DERIVED, Entity, Enum, Ref, StepModel, Str, Typed
from .step_types import SELECTS, TypeProblem, allowed

__all__ = ["RepairPlan", "plan_repairs", "format_value", "format_entity"]

_REMOVE = object()


@dataclass
class RepairPlan:
    """What to change: ``edits`` entity id -> its new statement ("" to remove it), ``extra``
    new statements (stand-ins), ``changed`` and ``removed`` ids, ``next_id`` the first free id."""

    edits: dict[int, str] = field(default_factory=dict)
    extra: list[str] = field(default_factory=list)
    changed: set[int] = field(default_factory=set)
    removed: set[int] = field(default_factory=set)
    next_id: int = 1


def format_value(v: Any) -> str:
    """A parameter value as STEP text (reals at full precision)."""
    if v is None:
        return "$"
    if v is DERIVED:
        return "*"
    if isinstance(v, Ref):
        return f"#{int(v)}"
    if isinstance(v, Str):
        return "'" + str(v).replace("'", "''") + "'"
    if isinstance(v, Enum):
        return f".{str(v)}."
    if isinstance(v, float):
        text = repr(v).upper()
        mant, e, exp = text.partition("E")
        if "." not in mant:
            mant += "."
        return mant + (e + exp if e else "")
    if isinstance(v, int):
        return str(v)
    if isinstance(v, Typed):
        return f"{v.name}({','.join(format_value(a) for a in v.args)})"
    if isinstance(v, list):
        return "(" + ",".join(format_value(a) for a in v) + ")"
    return str(v)  # a binary "..." literal


def format_entity(eid: int, parts: dict[str, list[Any]]) -> str:
    """The statement ``#id=TYPE(...);`` (or the complex ``#id=(A(...)B(...));``)."""
    body = "".join(f"{name}{format_value(vals)}" for name, vals in parts.items())
    return f"#{eid}={body};" if len(parts) == 1 else f"#{eid}=({body});"


def _copy(v: Any) -> Any:
    return [_copy(x) for x in v] if isinstance(v, list) else v


def _dim_near(model: StepModel, e: Entity) -> int:
    """The dimension of the geometry around ``e`` (2 in a pcurve's parameter space)."""
    seen = {e.id}
    frontier = list(e.refs)
    for _ in range(3):
        nxt = []
        for r in frontier:
            t = model.entities.get(r)
            if t is None or r in seen:
                continue
            seen.add(r)
            for name in ("CARTESIAN_POINT", "DIRECTION"):
                vals = t.parts.get(name)
                if vals and isinstance(vals[-1], list) and len(vals[-1]) in (2, 3):
                    return len(vals[-1])
            nxt.extend(t.refs)
        frontier = nxt
    return 3


class _Builder:
    def __init__(self, plan: RepairPlan) -> None:
        self.plan = plan

    def add(self, text: str) -> int:
        eid = self.plan.next_id
        self.plan.next_id += 1
        self.plan.extra.append(f"#{eid}={text};")
        return eid

    def point(self, dim: int) -> int:
        return self.add("CARTESIAN_POINT('',(" + ",".join(["0."] * dim) + "))")

    def direction(self, dim: int, axis: int = -1) -> int:
        v = ["0."] * dim
        v[axis] = "1."
        return self.add("DIRECTION('',(" + ",".join(v) + "))")

    def placement(self, dim: int) -> int:
        p = self.point(dim)
        if dim == 2:
            return self.add(f"AXIS2_PLACEMENT_2D('',#{p},#{self.direction(2, 0)})")
        return self.add(f"AXIS2_PLACEMENT_3D('',#{p},#{self.direction(3)},"
                        f"#{self.direction(3, 0)})")

    def stand_in(self, kind: str, dim: int) -> int | None:
        """A new entity of type ``kind`` (None when there is no neutral one)."""
        ok = allowed(kind)
        if "CARTESIAN_POINT" in ok:
            return self.point(dim)
        if "DIRECTION" in ok:
            return self.direction(dim)
        if "VECTOR" in ok:
            return self.add(f"VECTOR('',#{self.direction(dim)},1.)")
        if "AXIS2_PLACEMENT_3D" in ok or "AXIS2_PLACEMENT_2D" in ok:
            return self.placement(dim if kind in SELECTS else
                                  (2 if "AXIS2_PLACEMENT_3D" not in ok else 3))
        if "AXIS1_PLACEMENT" in ok:
            return self.add(f"AXIS1_PLACEMENT('',#{self.point(3)},#{self.direction(3)})")
        if "VERTEX_POINT" in ok:
            return self.add(f"VERTEX_POINT('',#{self.point(dim)})")
        if "LINE" in ok:
            vec = self.add(f"VECTOR('',#{self.direction(dim, 0)},1.)")
            return self.add(f"LINE('',#{self.point(dim)},#{vec})")
        if "PLANE" in ok:
            return self.add(f"PLANE('',#{self.placement(3)})")
        return None


def plan_repairs(model: StepModel, problems: list[TypeProblem], next_id: int) -> RepairPlan:
    """The changes that take every problem of ``problems`` out of the file (see the module)."""
    plan = RepairPlan(next_id=next_id)
    build = _Builder(plan)
    new_parts: dict[int, dict[str, list[Any]]] = {}
    doomed: list[int] = []
    for p in problems:
        e = model.entities.get(p.entity) if p.entity is not None else None
        if e is None:
            continue
        if p.expected is None or p.part not in e.parts:
            doomed.append(e.id)
            continue
        parts = new_parts.setdefault(e.id, {k: _copy(v) for k, v in e.parts.items()})
        vals = parts[p.part]
        if p.index >= len(vals):
            doomed.append(e.id)
            continue
        if p.item is None and p.optional:
            vals[p.index] = None  # an OPTIONAL attribute: left out
            continue
        dim = 2 if "DEFINITIONAL_REPRESENTATION" in e.parts else _dim_near(model, e)
        ref = build.stand_in(p.expected, dim)
        if p.item is None:
            if ref is None:
                doomed.append(e.id)
            else:
                vals[p.index] = Ref(ref)
            continue
        _set_item(vals, p.index, p.item, Ref(ref) if ref is not None else _REMOVE)
    refs = model.referrers()
    removed: set[int] = set()

    def parts_of(u: int) -> dict[str, list[Any]]:
        return new_parts.setdefault(u, {k: _copy(v) for k, v in model.entities[u].parts.items()})

    def cascade(todo: list[int]) -> None:
        while todo:
            r = todo.pop()
            if r in removed:
                continue
            removed.add(r)
            for u in refs.get(r, ()):
                if u in removed or u not in model.entities:
                    continue
                if _drop_ref(parts_of(u), r) or model.entities[u].is_bspline_curve():
                    todo.append(u)

    cascade(doomed)
    pending = True
    while pending:  # a list emptied by a removal: its holder goes too
        pending = False
        for eid, parts in list(new_parts.items()):
            if eid not in removed and any(_purge(vals) for vals in parts.values()):
                cascade([eid])
                pending = True
    for eid, parts in new_parts.items():
        if eid in removed:
            plan.edits[eid] = ""
        else:
            plan.edits[eid] = format_entity(eid, parts)
            plan.changed.add(eid)
    for eid in removed:
        plan.edits[eid] = ""
    plan.removed = removed
    return plan


def _set_item(vals: list[Any], index: int, item: int, new: Any) -> None:
    """Replace the ``item``-th reference (counting through nested lists) of ``vals[index]``."""
    count = 0

    def walk(v: list[Any]) -> bool:
        nonlocal count
        for k, x in enumerate(v):
            if isinstance(x, list):
                if walk(x):
                    return True
                continue
            if count == item:
                v[k] = new
                return True
            count += 1
        return False

    if isinstance(vals[index], list):
        walk(vals[index])


def _drop_ref(parts: dict[str, list[Any]], r: int) -> bool:
    """Take reference ``r`` out of the lists of ``parts``; True when it is also held outside
    a list (the holder cannot do without it)."""
    needed = False
    for vals in parts.values():
        for v in vals:
            if isinstance(v, Ref) and int(v) == r:
                needed = True
            elif isinstance(v, Typed) and _holds(v.args, r):
                needed = True
            elif isinstance(v, list):
                _mark(v, r)
    return needed


def _holds(v: Any, r: int) -> bool:
    if isinstance(v, Ref):
        return int(v) == r
    if isinstance(v, (list, tuple)):
        return any(_holds(x, r) for x in v)
    if isinstance(v, Typed):
        return _holds(v.args, r)
    return False


def _mark(v: list[Any], r: int) -> None:
    for k, x in enumerate(v):
        if isinstance(x, Ref) and int(x) == r:
            v[k] = _REMOVE
        elif isinstance(x, list):
            _mark(x, r)


def _purge(v: list[Any]) -> bool:
    """Drop the removed items (at any depth); True when a list lost its last item."""
    emptied = False
    for x in v:
        if isinstance(x, list):
            before = len(x)
            x[:] = [y for y in x if y is not _REMOVE]
            emptied |= before > 0 and not x
            emptied |= _purge(x)
    return emptied
