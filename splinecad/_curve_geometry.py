"""The measuring methods of a B-spline curve, as thin delegates to their modules.

:class:`CurveGeometry` is a base class of :class:`~splinecad.BSplineCurve`:
arc length (:mod:`splinecad.length`), tangent, curvature, torsion and frames
(:mod:`splinecad.geometry`) and the closest point (:mod:`splinecad.projection`).

Examples
--------
>>> from splinecad import BSplineCurve
>>> BSplineCurve([[0, 0], [3, 4]], [0, 0, 1, 1], 1).length()
5.0
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, Literal

from numpy.typing import ArrayLike, NDArray

if TYPE_CHECKING:
    import numpy as np

    from .bspline import BSplineCurve

    FloatArray = NDArray[np.float64]

Side = Literal["right", "left"]


class CurveGeometry:
    """Measuring methods of :class:`~splinecad.BSplineCurve` (a base class, not used alone)."""

    __slots__ = ()

    def _me(self) -> BSplineCurve:
        return self  # type: ignore[return-value]

    # -- arc length (splinecad.length) ----------------------------------------------------
    def length(self, t0: ArrayLike | None = None, t1: ArrayLike | None = None) -> Any:
        """Arc length from ``t0`` to ``t1``; see :func:`splinecad.length.curve_length`."""
        from .length import curve_length

        return curve_length(self._me(), t0, t1)

    def parameter_at_length(self, s: ArrayLike) -> Any:
        """The parameter at arc length ``s``; see :func:`splinecad.length.parameter_at_length`."""
        from .length import parameter_at_length

        return parameter_at_length(self._me(), s)

    def equal_length_parameters(self, n: int) -> FloatArray:
        """``n`` equally spaced parameters by length; see
        :func:`splinecad.length.equal_length_parameters`."""
        from .length import equal_length_parameters

        return equal_length_parameters(self._me(), n)

    # -- differential geometry (splinecad.geometry) ---------------------------------------
    def tangent(self, t: ArrayLike, *, side: Side = "right") -> FloatArray:
        """Unit tangent; see :func:`splinecad.geometry.tangent`."""
        from .geometry import tangent

        return tangent(self._me(), t, side=side)

    def curvature(self, t: ArrayLike, *, side: Side = "right") -> FloatArray:
        """Curvature; see :func:`splinecad.geometry.curvature`."""
        from .geometry import curvature

        return curvature(self._me(), t, side=side)

    def torsion(self, t: ArrayLike, *, side: Side = "right") -> FloatArray:
        """Torsion; see :func:`splinecad.geometry.torsion`."""
        from .geometry import torsion

        return torsion(self._me(), t, side=side)

    def frame(self, t: ArrayLike, *, kind: Literal["frenet", "rmf"] = "frenet",
              side: Side = "right", initial_normal: ArrayLike | None = None,
              ) -> tuple[FloatArray, FloatArray, FloatArray]:
        """Moving frame (T, N, B); see :func:`splinecad.geometry.frame`."""
        from .geometry import frame

        return frame(self._me(), t, kind=kind, side=side, initial_normal=initial_normal)

    # -- projection (splinecad.projection) ------------------------------------------------
    def closest_point(self, points: ArrayLike) -> tuple[FloatArray, FloatArray, FloatArray]:
        """Nearest parameters, points and distances; see
        :func:`splinecad.projection.closest_point`."""
        from .projection import closest_point

        return closest_point(self._me(), points)
