"""The example scripts run headless, each writing its STEP file into a given folder."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

pytest.importorskip("cadquery")
pytest.importorskip("build123d")

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
SCRIPTS = {
    "swept_tube_cadquery.py": ["swept_tube.step"],
    "build123d_profiles.py": ["vase.step"],
    "step_round_trip.py": ["curves_exact.step", "curves_occt.step"],
}


@pytest.mark.parametrize("script", sorted(SCRIPTS))
def test_example_runs(script: str, tmp_path: Path) -> None:
    from splinecad import step

    res = subprocess.run([sys.executable, str(EXAMPLES / script), str(tmp_path)],
                         capture_output=True, text=True, timeout=300, cwd=tmp_path)
    assert res.returncode == 0, res.stderr[-3000:]
    for name in SCRIPTS[script]:
        path = tmp_path / name
        assert path.is_file() and path.stat().st_size > 0
        step.read_step(path)  # a readable STEP file
    if script == "step_round_trip.py":
        assert "exact: curves_exact.step: largest change of a knot/pole/weight = 0.000e+00" \
            in res.stdout
    else:
        assert "valid: True" in res.stdout


def test_every_example_is_tested() -> None:
    assert sorted(p.name for p in EXAMPLES.glob("*.py")) == sorted(SCRIPTS)


def test_examples_need_an_output_folder() -> None:
    res = subprocess.run([sys.executable, str(EXAMPLES / "step_round_trip.py")],
                         capture_output=True, text=True, timeout=120)
    assert res.returncode != 0 and "Usage" in res.stderr
