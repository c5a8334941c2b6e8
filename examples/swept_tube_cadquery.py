"""A tube swept along a smooth closed spline, in cadquery, saved as STEP.

The spine is splinecad's periodic C2 interpolating cubic through a few points
(cadquery's own periodic spline is only C1 at its seam).

Usage: python swept_tube_cadquery.py OUTPUT_FOLDER
"""

from __future__ import annotations

import sys
from pathlib import Path

import cadquery as cq
import numpy as np

import splinecad
import splinecad.cadquery as scq  # registers Workplane.bspline
from splinecad import step


def main(out: Path) -> Path:
    s = np.linspace(0, 2 * np.pi, 10, endpoint=False)
    points = np.stack([50 * np.cos(s), 35 * np.sin(s), 8 * np.sin(3 * s)], axis=1)
    spine = splinecad.interpolate_cubic(points, end="periodic")

    start, tangent = spine.derivatives(spine.domain[0], 1)
    plane = cq.Plane(origin=tuple(start), xDir=tuple(np.cross(tangent, [0.0, 0.0, 1.0])),
                     normal=tuple(tangent))
    path = cq.Workplane().add(scq.to_cq_wire(spine))
    tube = cq.Workplane(plane).circle(3.0).sweep(path, isFrenet=True)

    target = step.write_step(tube.val(), out / "swept_tube.step")
    print(f"tube volume {tube.val().Volume():.3f} mm^3, valid: {tube.val().isValid()}")
    print(f"wrote {target}")
    return target


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    main(Path(sys.argv[1]))
