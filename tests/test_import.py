"""``import splinecad`` stays light: no CAD kernel, plotting or Hypothesis."""

from __future__ import annotations

import json
import subprocess
import sys

HEAVY = ["OCP", "cadquery", "build123d", "pyvista", "hypothesis", "matplotlib", "vtk"]

PROBE = """
import json, sys
import splinecad
from splinecad import BSplineCurve, knots
c = BSplineCurve([[0, 0], [1, 1], [2, 0]], knots.clamped_uniform(3, 2), 2)
c(0.5); c.derivatives([0.1, 0.9], 2); c.insert_knot(0.5).elevate_degree().split(0.3)
heavy = {heavy!r}
print(json.dumps(sorted(m for m in sys.modules if m.split('.')[0] in heavy)))
"""


def run(code: str) -> list[str]:
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         timeout=120, check=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


def test_import_splinecad_loads_no_heavy_dependency():
    assert run(PROBE.format(heavy=HEAVY)) == []


def test_strategies_is_where_hypothesis_comes_in():
    code = ("import json, sys\nimport splinecad.strategies\n"
            "print(json.dumps(['hypothesis' in sys.modules, 'OCP' in sys.modules]))")
    assert run(code) == [True, False]
