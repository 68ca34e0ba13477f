"""Shared fixtures: a seeded random generator and the symbolic (CasADi) side."""

from __future__ import annotations

import numpy as np
import pytest

SEED = 20261213


@pytest.fixture
def rng():
    return np.random.default_rng(SEED)


@pytest.fixture(scope="session")
def derived():
    """{C name: GenFunction} of every model, derived afresh by CasADi."""
    from codegen.derive import derive
    from codegen.models import MODELS

    out = {}
    for m in MODELS:
        out.update(derive(m))
    return out


# ---- property-based testing: a fixed seed and a bounded budget unless HYPOTHESIS_PROFILE=fuzz
import os  # noqa: E402

from hypothesis import HealthCheck, settings  # noqa: E402

settings.register_profile(
    "ci", max_examples=150, derandomize=True, deadline=None, suppress_health_check=[HealthCheck.too_slow]
)
settings.register_profile("fuzz", max_examples=5000, deadline=None, suppress_health_check=[HealthCheck.too_slow])
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "ci"))

from tests._fuzzcount import FUZZ_CASES  # noqa: E402


def pytest_terminal_summary(terminalreporter):
    if FUZZ_CASES:
        total = sum(FUZZ_CASES.values())
        parts = ", ".join(f"{k} {v}" for k, v in sorted(FUZZ_CASES.items()))
        terminalreporter.write_line(f"fuzz: {total} cases ({parts})")
