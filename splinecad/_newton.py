"""One safeguarded Newton step for many increasing scalar equations at once (private).

Arc length (:mod:`splinecad.length`) solves ``s(t) = s`` and closest points
(:mod:`splinecad.projection`) solve ``C'(t) . (C(t) - q) = 0``, each inside a
bracket ``[a, b]`` where the function goes from negative to positive.  Each
iteration shrinks the bracket at the current point and takes Newton's step,
or bisects where the step is not finite, leaves the bracket or the slope is
not positive.

Examples
--------
>>> import numpy as np
>>> x = np.array([1.0]); a = np.array([0.0]); b = np.array([2.0])
>>> new, mid, bad = newton_step(x, x**2 - 2, 2 * x, a, b, np.array([0]))
>>> float(new[0]), float(a[0]), bool(bad[0])
(1.5, 1.0, False)
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

__all__ = ["newton_step"]

FloatArray = NDArray[np.float64]


def newton_step(x: FloatArray, f: FloatArray, fp: FloatArray, a: FloatArray, b: FloatArray,
                idx: NDArray[np.intp]) -> tuple[FloatArray, FloatArray, NDArray[np.bool_]]:
    """The next iterates of the equations ``idx`` at ``x`` with values ``f`` and slopes ``fp``.

    ``a[idx]`` and ``b[idx]`` (the brackets) are narrowed in place to the side
    of ``x`` that keeps the sign change.  Returns ``(new, mid, bad)``: the
    next iterates, the brackets' midpoints and where Newton's step was refused
    (and ``new`` is the midpoint).
    """
    neg = f < 0
    a[idx] = np.where(neg, x, a[idx])
    b[idx] = np.where(neg, b[idx], x)
    with np.errstate(divide="ignore", invalid="ignore"):
        step = x - f / fp
    mid = 0.5 * (a[idx] + b[idx])
    bad = ~np.isfinite(step) | (step < a[idx]) | (step > b[idx]) | (fp <= 0)
    return np.where(bad, mid, step), mid, bad
