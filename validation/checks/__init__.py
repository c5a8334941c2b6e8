"""The checks run on every case, in report order.

Each check takes a :class:`~validation.checks.base.Context` and returns a
:class:`~validation.checks.base.CheckResult` stating what it measured, its
tolerance and pass / fail / n/a.
"""

from __future__ import annotations

import traceback
from collections.abc import Callable

from ..cases import Case
from . import (
    continuity,
    editing,
    evaluation,
    families,
    fitting,
    frames,
    operations,
    properties,
    removal,
    toolkit,
)
from .base import ERROR, TOL, CheckResult, Context

Check = Callable[[Context], CheckResult]

#: Check name -> function, in the order of the report's columns.
CHECKS: dict[str, Check] = {
    "eval-random": evaluation.eval_random,
    "eval-knots": evaluation.eval_knots,
    "eval-scipy": evaluation.eval_scipy,
    "continuity": continuity.continuity,
    "continuity-api": continuity.continuity_api,
    "clamped-ends": properties.clamped_ends,
    "convex-hull": properties.convex_hull,
    "local-control": properties.local_control,
    "collinear": properties.collinear,
    "coincident": properties.coincident,
    "insert-knot": operations.insert_knot,
    "elevate-degree": operations.elevate_degree,
    "remove-knot": removal.remove_knot,
    "interpolation": families.interpolation,
    "family": families.family,
    "step-roundtrip": operations.step_roundtrip,
    "length": toolkit.length,
    "geometry": toolkit.geometry,
    "frames": frames.frames,
    "closest-point": toolkit.closest_point,
    "conics": toolkit.conics,
    "segment": editing.segment,
    "reversed": editing.reversed_check,
    "seam": editing.seam,
    "join": editing.join,
    "reduce-degree": editing.reduce_degree,
    "approximation": fitting.approximation,
    "interpolate-occt": fitting.interpolate_occt,
}

__all__ = ["CHECKS", "TOL", "CheckResult", "Context", "run_checks"]


def run_checks(case: Case, names: list[str] | None = None) -> list[CheckResult]:
    """Run the checks (all by default) on one case; an exception becomes an "error" result."""
    ctx = Context(case)
    out = []
    for name in names or list(CHECKS):
        try:
            res = CHECKS[name](ctx)
        except Exception as exc:  # a crash in a check is a finding, not a stop
            tb = traceback.format_exc(limit=4).strip().splitlines()
            res = CheckResult(name, ERROR, detail=f"{type(exc).__name__}: {exc}",
                              extra={"traceback": tb[-6:]})
        res.check = name
        out.append(res)
    return out
