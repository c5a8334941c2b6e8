"""Shared fixtures (Hypothesis profiles are set in the root conftest.py)."""

from __future__ import annotations

from pathlib import Path

import pytest

CORPUS = Path(__file__).resolve().parents[2] / "shared" / "corpus" / "step"


@pytest.fixture(scope="session")
def step_corpus() -> list[Path]:
    """The shared STEP corpus (../shared/corpus/step), skipping when absent."""
    files = sorted(CORPUS.glob("*.st*p")) if CORPUS.is_dir() else []
    if not files:
        pytest.skip(f"STEP corpus not found at {CORPUS}")
    return files
