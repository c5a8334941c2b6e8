"""Root pytest configuration: Hypothesis profiles.

Profiles: ``ci`` (quick; the default, used by `make test` and CI), ``dev``, and
``thorough`` (many more examples).  Choose one with
``make test PYTEST_ARGS=--hypothesis-profile=thorough`` or the
``HYPOTHESIS_PROFILE`` environment variable.  This file is loaded before
Hypothesis reads its command-line option, so the option wins.
"""

from __future__ import annotations

import os

from hypothesis import HealthCheck, settings

_QUIET = [HealthCheck.too_slow, HealthCheck.data_too_large, HealthCheck.filter_too_much]

settings.register_profile("ci", max_examples=40, deadline=None, derandomize=True,
                          suppress_health_check=_QUIET, print_blob=True)
settings.register_profile("dev", max_examples=150, deadline=None,
                          suppress_health_check=_QUIET, print_blob=True)
settings.register_profile("thorough", max_examples=2000, deadline=None,
                          suppress_health_check=_QUIET, print_blob=True)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "ci"))
