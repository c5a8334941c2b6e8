"""Test configuration: Hypothesis profiles and shared fixtures.

Profiles: ``ci`` (quick, the default under CI and `make test`), ``dev``, and
``thorough`` (many more examples).  Choose with ``--hypothesis-profile=thorough``
or the ``HYPOTHESIS_PROFILE`` environment variable.
"""

from __future__ import annotations

import os
from pathlib import Path

import pytest
from hypothesis import HealthCheck, settings

settings.register_profile(
    "ci", max_examples=40, deadline=None, derandomize=True,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
)
settings.register_profile(
    "dev", max_examples=100, deadline=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
)
settings.register_profile(
    "thorough", max_examples=2000, deadline=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "ci"))

CORPUS = Path(__file__).resolve().parents[2] / "shared" / "corpus" / "step"


@pytest.fixture(scope="session")
def step_corpus() -> list[Path]:
    """The shared STEP corpus (../shared/corpus/step), skipping when absent."""
    files = sorted(CORPUS.glob("*.st*p")) if CORPUS.is_dir() else []
    if not files:
        pytest.skip(f"STEP corpus not found at {CORPUS}")
    return files
