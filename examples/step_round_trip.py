"""Export curves to STEP and read them back: splinecad's exact writer vs OCCT's default.

Prints the largest change of any knot, pole or weight after the round trip.

Usage: python step_round_trip.py OUTPUT_FOLDER
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

from splinecad import BSplineCurve, knots, step


def deviation(a: BSplineCurve, b: BSplineCurve) -> float:
    """Largest absolute change of a knot, a pole or a weight."""
    parts = [np.abs(a.knots - b.knots).max(), np.abs(a.control_points - b.control_points).max()]
    if a.weights is not None and b.weights is not None:
        parts.append(np.abs(a.weights - b.weights).max())
    return float(max(parts))


def main(out: Path) -> dict[str, float]:
    rng = np.random.default_rng(2026)
    curves = [
        BSplineCurve(rng.uniform(-100, 100, (12, 3)),
                     knots.clamped_from_parameters(np.sort(rng.uniform(0, 1, 12)), 3), 3),
        BSplineCurve(rng.uniform(-1, 1, (8, 3)) / 3, knots.clamped_uniform(8, 5), 5,
                     weights=rng.uniform(0.5, 2.0, 8)),
        BSplineCurve.closed(rng.uniform(-50, 50, (9, 3)), 3),
    ]
    result = {}
    for precision in ("exact", "occt"):
        path = step.write_step(curves, out / f"curves_{precision}.step", precision=precision)
        back = [rec.curve for rec in step.read_step(path)]
        worst = max(deviation(c, b) for c, b in zip(curves, back, strict=True))
        result[precision] = worst
        print(f"{precision:>5}: {path.name}: largest change of a knot/pole/weight = {worst:.3e}")
    return result


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    main(Path(sys.argv[1]))
