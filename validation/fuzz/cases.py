"""A fuzz input: named values, statements that build objects, one call, and its oracle.

A :class:`Case` is rebuilt from ``(seed, index)`` alone (see
:mod:`validation.fuzz.generators`), so the parent never ships inputs to the
workers and every finding reproduces from two integers.  :meth:`Case.code`
is the finding's stand-alone reproducer: the very statements the worker ran.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np

Expect = Literal["ok", "error", "either"]

#: names a reproducer may use, with the import that provides each
IMPORTS = {
    "np": "import numpy as np",
    "math": "import math",
    "pickle": "import pickle",
    "tempfile": "import tempfile",
    "mutate_step": "from validation.fuzz.helpers import mutate_step",
    "threaded_first_call": "from validation.fuzz.helpers import threaded_first_call",
    "BSplineCurve": "from splinecad import BSplineCurve",
    "BezierCurve": "from splinecad.bezier import BezierCurve",
    "bezier": "from splinecad import bezier",
    "knots": "from splinecad import knots",
    "basis": "from splinecad import basis",
    "hermite": "from splinecad import hermite",
    "hermite_spline": "from splinecad.hermite import hermite_spline",
    "cardinal_spline": "from splinecad.cardinal import cardinal_spline",
    "interpolate_cubic": "from splinecad.interpolate import interpolate_cubic",
    "interpolate": "from splinecad import interpolate",
    "continuity_at": "from splinecad.continuity import continuity_at",
    "join_continuity": "from splinecad.continuity import join_continuity",
    "continuity": "from splinecad import continuity",
    "occ": "from splinecad import occ",
    "step": "from splinecad import step",
    "plot": "from splinecad import plot",
}


@dataclass
class Case:
    """One generated input.

    Attributes
    ----------
    family : str
        The generator family (``eval``, ``ops``, ``bad-args``, ``step-mutation``...).
    function : str
        The public function or method under test, e.g. ``BSplineCurve.derivatives``.
    values : dict
        Named inputs (numbers, strings, numpy arrays, lists).
    pre : list of str
        Statements that build the objects the call needs (a construction that
        raises is judged like the call itself).
    expr : str
        The call; its value is ``result``.
    expect : {"ok", "error", "either"}
        ``ok``: valid input, must return a correct result; ``error``: malformed
        input, must raise a SplineError; ``either``: valid but extreme input
        that the documented limits allow refusing with a SplineError.
    oracle : str or None
        Name of the check applied to ``result`` (see :mod:`validation.fuzz.oracles`).
    args : dict
        Extra data for the oracle.
    argname : tuple of str
        For ``error`` cases: the argument(s) a clear message names.
    isolate : bool
        Run in a forked child (calls known to be able to kill the process).
    """

    family: str
    function: str
    values: dict[str, Any]
    pre: list[str]
    expr: str
    expect: Expect = "ok"
    oracle: str | None = None
    args: dict[str, Any] = field(default_factory=dict)
    argname: tuple[str, ...] = ()
    isolate: bool = False
    index: int = -1
    seed: int = 0

    def code(self) -> str:
        """A stand-alone Python reproducer of this input."""
        body = [f"{k} = {literal(v)}" for k, v in self.values.items()]
        body += self.pre
        body.append(f"result = {self.expr}")
        body.append("print(result)")
        text = "\n".join(body)
        used = set(re.findall(r"[A-Za-z_][A-Za-z_0-9]*", text))
        head = [line for name, line in IMPORTS.items() if name in used]
        return "\n".join(sorted(set(head), key=head.index) + body) + "\n"


def literal(v: Any) -> str:
    """Python source that rebuilds ``v`` exactly (floats by repr, which round-trips)."""
    if isinstance(v, np.ndarray):
        if v.dtype == object:
            return f"np.array({_lit(v.tolist())}, dtype=object)"
        if v.dtype.kind == "c":
            return f"np.array({_lit(v.tolist())})"
        if v.dtype.kind == "f":
            return f"np.array({_lit(v.tolist())}, dtype=float)"
        return f"np.array({_lit(v.tolist())})"
    return _lit(v)


def _lit(v: Any) -> str:
    if isinstance(v, float):
        if v != v:
            return "math.nan"
        if v in (float("inf"), float("-inf")):
            return "math.inf" if v > 0 else "-math.inf"
        return repr(v)
    if isinstance(v, np.floating):
        return _lit(float(v))
    if isinstance(v, np.integer):
        return repr(int(v))
    if isinstance(v, list):
        return "[" + ", ".join(_lit(x) for x in v) + "]"
    if isinstance(v, tuple):
        return "(" + ", ".join(_lit(x) for x in v) + ("," if len(v) == 1 else "") + ")"
    if isinstance(v, dict):
        return "{" + ", ".join(f"{_lit(k)}: {_lit(x)}" for k, x in v.items()) + "}"
    if isinstance(v, np.ndarray):
        return literal(v)
    return repr(v)
