"""A build123d vase: a splinecad profile revolved, a splinecad rim lofted on top.

Usage: python build123d_profiles.py OUTPUT_FOLDER
"""

from __future__ import annotations

import sys
from pathlib import Path

import build123d as bd
import numpy as np

from splinecad import BSplineCurve, knots, step
from splinecad.build123d import BSplineLine, to_b3d_edge


def main(out: Path) -> Path:
    # the side profile in the XZ plane (x = radius), from the axis out and back to it
    profile = BSplineCurve([[0, 0, 0], [20, 0, 0], [28, 0, 15], [10, 0, 35], [16, 0, 60],
                            [0, 0, 60]], knots.clamped_uniform(6, 3), 3)
    with bd.BuildPart() as vase:
        with bd.BuildLine() as outline:
            BSplineLine(profile)
            bd.Line((0, 0, 60), (0, 0, 0))
        bd.revolve(bd.Face(bd.Wire(outline.edges())), axis=bd.Axis.Z)

    # a wavy rim (closed curves, algebra mode), lofted and fused on top
    s = np.linspace(0, 2 * np.pi, 12, endpoint=False)
    radius = 14 + 2 * np.cos(6 * s)
    ring = np.stack([radius * np.cos(s), radius * np.sin(s)], axis=1)
    faces = [bd.Face(bd.Wire([to_b3d_edge(BSplineCurve.closed(ring * scale, 3))]))
             .moved(bd.Location((0, 0, z))) for z, scale in ((59.0, 1.0), (70.0, 1.15))]
    part = vase.part + bd.loft(faces)

    target = step.write_step(part, out / "vase.step")
    print(f"vase volume {part.volume:.3f} mm^3, valid: {part.is_valid}")
    print(f"wrote {target}")
    return target


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    main(Path(sys.argv[1]))
