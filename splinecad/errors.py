"""The exception hierarchy of splinecad.

Every error that splinecad raises on bad input is a :class:`SplineError`, which
is also a :class:`ValueError`, so ``except ValueError`` keeps working.  Each
kind of mistake has its own subclass, and each message names the argument and
the numbers involved.

Examples
--------
>>> import splinecad
>>> from splinecad.errors import KnotVectorError
>>> try:
...     splinecad.BSplineCurve([[0.0], [1.0]], [0.0, 0.0, 1.0, 0.5], 1)
... except KnotVectorError as exc:
...     print(exc)
knots must be non-decreasing: knots[3] = 0.5 < knots[2] = 1
"""

from __future__ import annotations

__all__ = [
    "SplineError",
    "InputTypeError",
    "NonFiniteError",
    "KnotVectorError",
    "KnotRemovalError",
    "DegreeReductionError",
    "JoinError",
    "DegreeError",
    "DimensionError",
    "ControlPointsError",
    "DomainError",
    "WeightsError",
    "RationalError",
    "InterpolationError",
    "ParameterError",
    "TangentError",
    "ApproximationError",
    "ToleranceError",
    "TensionError",
    "OCCTError",
    "OCCTLimitError",
    "StepError",
    "StepFileError",
    "ReportError",
]


class SplineError(ValueError):
    """Base class of every error splinecad raises on bad input."""


class InputTypeError(SplineError, TypeError):
    """An argument is not numeric, or is a ragged (non-rectangular) sequence."""


class NonFiniteError(SplineError):
    """An argument holds NaN or infinity."""


class KnotVectorError(SplineError):
    """A knot vector is malformed: decreasing, wrong length, impossible multiplicity."""


class KnotRemovalError(SplineError):
    """A knot cannot be removed (as many times as asked) within the tolerance.

    ``deviation`` is how far the first removal that failed would move the
    curve, relative to its size (``inf`` when the multiplicity is too low);
    ``removed`` is how many removals would succeed.
    """

    def __init__(self, message: str, *, deviation: float, removed: int = 0) -> None:
        super().__init__(message)
        self.deviation = float(deviation)
        self.removed = int(removed)

    def __reduce__(self) -> tuple[object, ...]:
        return (_knot_removal_error, (str(self), self.deviation, self.removed))


def _knot_removal_error(message: str, deviation: float, removed: int) -> KnotRemovalError:
    return KnotRemovalError(message, deviation=deviation, removed=removed)


class DegreeReductionError(SplineError):
    """A curve cannot be reduced to one degree less within the tolerance.

    ``deviation`` is the error bound (relative to the curve's size) that the
    reduction would reach (``inf`` when it cannot be computed) and ``tol`` the
    tolerance it was held to.
    """

    def __init__(self, message: str, *, deviation: float, tol: float) -> None:
        super().__init__(message)
        self.deviation = float(deviation)
        self.tol = float(tol)

    def __reduce__(self) -> tuple[object, ...]:
        return (_degree_reduction_error, (str(self), self.deviation, self.tol))


def _degree_reduction_error(message: str, deviation: float, tol: float
                            ) -> DegreeReductionError:
    return DegreeReductionError(message, deviation=deviation, tol=tol)


class JoinError(SplineError):
    """Curves cannot be joined: an end does not meet the next start within the tolerance.

    ``index`` is the curve whose start misses the end of ``curves[index - 1]``
    and ``gap`` the distance between them.
    """

    def __init__(self, message: str, *, index: int, gap: float) -> None:
        super().__init__(message)
        self.index = int(index)
        self.gap = float(gap)

    def __reduce__(self) -> tuple[object, ...]:
        return (_join_error, (str(self), self.index, self.gap))


def _join_error(message: str, index: int, gap: float) -> JoinError:
    return JoinError(message, index=index, gap=gap)


class DegreeError(SplineError):
    """A degree is not a whole number >= 1, or does not fit the data."""


class DimensionError(SplineError):
    """Control points or other arrays have the wrong shape or dimension."""


#: Control-point problems (count, shape) are dimension errors.
ControlPointsError = DimensionError


class DomainError(SplineError):
    """A parameter lies outside the curve's domain, or the domain is empty."""


class WeightsError(SplineError):
    """NURBS weights are not positive, or their count does not match."""


class RationalError(SplineError):
    """An operation is defined only for non-rational curves."""


class InterpolationError(SplineError):
    """Interpolation data cannot define a curve (too few points, zero chords, ...)."""


class ParameterError(InterpolationError):
    """Parameter values are not strictly increasing or do not match the points."""


class TangentError(InterpolationError):
    """Tangents have the wrong shape or are missing for the chosen end condition."""


class ApproximationError(InterpolationError):
    """No curve within the tolerance was found (within the control-point budget).

    ``tol`` is the tolerance asked for, ``deviation`` the smallest maximum
    distance reached and ``n_control`` the control-point count it was
    reached with.
    """

    def __init__(self, message: str, *, tol: float, deviation: float, n_control: int) -> None:
        super().__init__(message)
        self.tol = float(tol)
        self.deviation = float(deviation)
        self.n_control = int(n_control)

    def __reduce__(self) -> tuple[object, ...]:
        return (_approximation_error, (str(self), self.tol, self.deviation, self.n_control))


def _approximation_error(message: str, tol: float, deviation: float,
                         n_control: int) -> ApproximationError:
    return ApproximationError(message, tol=tol, deviation=deviation, n_control=n_control)


class ToleranceError(SplineError):
    """A tolerance or a budget argument is not a finite positive number (or count)."""


class TensionError(SplineError):
    """A cardinal-spline tension lies outside its sensible range."""


class OCCTError(SplineError):
    """OpenCASCADE refused an input or an operation failed inside it."""


class OCCTLimitError(OCCTError):
    """A curve lies outside what OpenCASCADE can represent (e.g. degree > 25)."""


class StepError(SplineError):
    """Reading or writing a STEP file failed."""


class StepFileError(StepError):
    """A STEP file is missing, empty, truncated or malformed.

    ``path`` is the file and ``problems`` what was found, each naming its STEP
    entity (``#id``) where there is one (see :func:`splinecad.step.read_step`).
    """

    def __init__(self, message: str, *, path: str | None = None,
                 problems: tuple[object, ...] = ()) -> None:
        super().__init__(message)
        self.path = path
        self.problems = tuple(problems)

    def __reduce__(self) -> tuple[object, ...]:  # keep path and problems through pickle
        return (_rebuild_step_file_error, (str(self), self.path, self.problems))


def _rebuild_step_file_error(message: str, path: str | None,
                             problems: tuple[object, ...]) -> StepFileError:
    return StepFileError(message, path=path, problems=problems)


class ReportError(SplineError):
    """A validation report cannot be written (e.g. the folder is not writable)."""
