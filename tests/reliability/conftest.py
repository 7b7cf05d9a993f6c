"""Hypothesis profiles of the property-based tests (tests/reliability/test_prop_*.py).

Why two profiles: ``make test`` must stay fast and give the same verdict on every run, so the
default ``ci`` profile tries a bounded, derandomised set of examples and keeps no database;
``make fuzz`` (``HYPOTHESIS_PROFILE=deep``) tries many more, randomly, and keeps the failures it
finds in build/hypothesis/examples so that the next run replays them first.
"""

from __future__ import annotations

import os
from pathlib import Path

from hypothesis import HealthCheck, settings
from hypothesis.configuration import set_hypothesis_home_dir
from hypothesis.database import DirectoryBasedExampleDatabase

#: Hypothesis' own files (its example database, caches) go to build/, not into the source tree.
HOME = Path(__file__).resolve().parents[2] / "build" / "hypothesis"
set_hypothesis_home_dir(str(HOME))
_SLOW_OK = [HealthCheck.too_slow, HealthCheck.data_too_large]
settings.register_profile(
    "ci",
    max_examples=40,
    deadline=None,
    derandomize=True,
    database=None,
    suppress_health_check=_SLOW_OK,
    print_blob=True,
)
settings.register_profile(
    "deep",
    max_examples=3000,
    deadline=None,
    suppress_health_check=_SLOW_OK,
    database=DirectoryBasedExampleDatabase(str(HOME / "examples")),
    print_blob=True,
)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "ci"))
