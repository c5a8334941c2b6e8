"""Text and dict forms of a :class:`~splinecad.BSplineCurve` that rebuild it exactly.

``repr(curve)`` is a constructor call with every number written by Python's
shortest round-trip float repr, so ``eval(repr(c)) == c`` bit for bit (with
``BSplineCurve`` in scope), up to :data:`REPR_MAX_CONTROL` control points;
beyond that a one-line summary that says how to get the full data.
``to_dict``/``from_dict`` give a JSON-ready dict (plain lists, floats, ints).

Examples
--------
>>> from splinecad import BSplineCurve
>>> c = BSplineCurve([[0, 0], [1, 2], [3, 2], [4, 0]], [0, 0, 0, 0, 1, 1, 1, 1], 3)
>>> c
BSplineCurve([[0.0, 0.0], [1.0, 2.0], [3.0, 2.0], [4.0, 0.0]], [0.0, 0.0, 0.0, 0.0, 1.0, 1.0, 1.0, 1.0], degree=3)
>>> eval(repr(c)) == c
True
>>> BSplineCurve.from_dict(c.to_dict()) == c
True
"""  # noqa: E501

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from .errors import InputTypeError

if TYPE_CHECKING:
    from .bspline import BSplineCurve

#: Curves with more control points get the short repr (a summary, not a constructor call).
REPR_MAX_CONTROL = 500

#: ``to_dict()["format"]``: bumped when the layout changes.
DICT_FORMAT = 1


def _floats(a: np.ndarray) -> str:
    """A nested list literal of floats with full precision (Python's float repr)."""
    return repr(np.asarray(a, dtype=np.float64).tolist())


def curve_repr(c: BSplineCurve) -> str:
    """``BSplineCurve(...)`` / ``BSplineCurve.closed(...)`` that rebuilds ``c`` exactly."""
    if c.n_control > REPR_MAX_CONTROL:
        kind = "closed " if c.is_periodic else ""
        rat = "rational " if c.is_rational else ""
        a, b = c.domain
        return (f"<{kind}{rat}BSplineCurve degree={c.degree} n={c.n_control} dim={c.dim}"
                f" domain=[{a!r}, {b!r}]; too long to print, rebuild it from"
                " curve.to_dict() with BSplineCurve.from_dict>")
    w = c.periodic_weights
    weights = "" if w is None else f", weights={_floats(w)}"
    if c.is_periodic:
        assert c.periodic_knots is not None
        return (f"BSplineCurve.closed({_floats(c.periodic_control_points)}, degree={c.degree},"
                f" knots={_floats(c.periodic_knots)}{weights})")
    return (f"BSplineCurve({_floats(c.control_points)}, {_floats(c.knots)},"
            f" degree={c.degree}{weights})")


def curve_to_dict(c: BSplineCurve) -> dict[str, Any]:
    """JSON-ready dict: ``type``, ``format``, ``degree``, ``periodic``, ``control_points``,
    ``knots``, ``weights`` (None when not rational).

    For a closed curve the control points and knots are the ones given to
    :meth:`BSplineCurve.closed` (one period), otherwise the flat knot vector.
    """
    w = c.periodic_weights
    knots = c.periodic_knots if c.is_periodic else c.knots
    assert knots is not None
    return {"type": "BSplineCurve", "format": DICT_FORMAT, "degree": c.degree,
            "periodic": c.is_periodic,
            "control_points": np.asarray(c.periodic_control_points).tolist(),
            "knots": np.asarray(knots).tolist(),
            "weights": None if w is None else np.asarray(w).tolist()}


def curve_from_dict(cls: type[BSplineCurve], data: Any) -> BSplineCurve:
    """The curve of :func:`curve_to_dict`; every array is validated as in the constructor.

    Raises
    ------
    InputTypeError
        When ``data`` is not a mapping with the keys ``degree``,
        ``control_points`` and ``knots`` (``periodic``, ``weights`` optional).
    """
    if not hasattr(data, "get") or not hasattr(data, "keys"):
        raise InputTypeError(f"data must be a dict from BSplineCurve.to_dict(), got"
                             f" {type(data).__name__}")
    missing = [k for k in ("degree", "control_points", "knots") if k not in data]
    if missing:
        raise InputTypeError(f"data is missing the key(s) {', '.join(missing)}; it has"
                             f" {sorted(map(str, data.keys()))}")
    if data.get("type", "BSplineCurve") != "BSplineCurve":
        raise InputTypeError(f"data['type'] must be 'BSplineCurve', got {data['type']!r}")
    fmt = data.get("format", DICT_FORMAT)
    if fmt != DICT_FORMAT:
        raise InputTypeError(f"data['format'] = {fmt!r} is not supported (this version"
                             f" reads format {DICT_FORMAT})")
    periodic = data.get("periodic", False)
    if not isinstance(periodic, bool):
        raise InputTypeError(f"data['periodic'] must be true or false, got {periodic!r}")
    weights = data.get("weights")
    if periodic:
        return cls.closed(data["control_points"], data["degree"], knots=data["knots"],
                          weights=weights)
    return cls(data["control_points"], data["knots"], data["degree"], weights=weights)
