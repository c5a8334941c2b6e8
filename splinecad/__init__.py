"""splinecad: exact, fast B-splines for CAD, cross-checked against OpenCASCADE.

The core (:class:`BSplineCurve`, :mod:`splinecad.knots`, :mod:`splinecad.basis`)
needs only numpy, scipy and numba.  The curve families, the OpenCASCADE bridge,
STEP, plotting and the Hypothesis strategies live in their own modules and are
imported on first use, so ``import splinecad`` loads no CAD kernel.

Examples
--------
>>> import splinecad
>>> c = splinecad.BSplineCurve([[0, 0], [1, 1], [2, 0]], splinecad.knots.clamped_uniform(3, 2), 2)
>>> c(0.5)
array([1. , 0.5])
"""

from __future__ import annotations

import importlib
from typing import Any

from . import basis, errors, knots
from .bspline import BSplineCurve
from .errors import SplineError

__version__ = "0.1.0"

# public names provided by modules loaded on first access
_LAZY = {
    "BezierCurve": "bezier",
    "hermite_spline": "hermite",
    "cardinal_spline": "cardinal",
    "interpolate_cubic": "interpolate",
    "continuity_at": "continuity",
    "join_continuity": "continuity",
    "interpolate_curve": "fitting",
    "join": "joining",
    "approximate_curve": "approximate",
}
_LAZY_MODULES = {"occ", "step", "strategies", "plot", "continuity", "interpolate",
                 "bezier", "hermite", "cardinal", "cli", "conics", "length", "geometry",
                 "projection", "fitting", "joining", "approximate"}

__all__ = ["BSplineCurve", "SplineError", "basis", "errors", "hermite", "knots", *sorted(_LAZY)]


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        module = importlib.import_module(f".{_LAZY[name]}", __name__)
        return getattr(module, name)
    if name in _LAZY_MODULES:
        return importlib.import_module(f".{name}", __name__)
    raise AttributeError(f"module 'splinecad' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_LAZY) | _LAZY_MODULES)
