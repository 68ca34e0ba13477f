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
