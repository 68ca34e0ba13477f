"""Shared fixtures: a seeded random generator and the symbolic (CasADi) side."""

from __future__ import annotations

import os
from pathlib import Path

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


#: the SCARAPID_CACHE the session was started with (.ci/run sets one that its later stages share)
_OUTER_CACHE = os.environ.get("SCARAPID_CACHE")


@pytest.fixture(scope="session")
def shared_cache(tmp_path_factory):
    """One ``SCARAPID_CACHE`` for the whole session, shared by the pytest-xdist workers: a family built on
    demand by one test is loaded by the others (two workers that need one key build it once: the runtime's
    file lock), so the suite compiles each such family once. It is the ``SCARAPID_CACHE`` the session was
    started with if one was given (entries are keyed by everything they are built from and checked on
    every load), else a directory of the session's."""
    if _OUTER_CACHE:
        cache = Path(_OUTER_CACHE)
    else:
        base = tmp_path_factory.getbasetemp()
        if os.environ.get("PYTEST_XDIST_WORKER"):  # each worker's basetemp lies in the session's
            base = base.parent
        cache = base / "scarapid-cache-shared"
    cache.mkdir(parents=True, exist_ok=True)
    return cache


@pytest.fixture(scope="session", autouse=True)
def _session_cache(shared_cache):
    """Every test runs with ``SCARAPID_CACHE`` = :func:`shared_cache` (a test may set its own): the loops a
    scenario builds on demand never go to the user's cache directory."""
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("SCARAPID_CACHE", str(shared_cache))
        yield


@pytest.fixture
def tmpfs():
    """``tmpfs(at, size=None, free=None)``: a tmpfs (of ``size``, e.g. "64k") mounted at a fresh directory ``at``.

    With ``free``, a file ``at/fill`` takes all but ``free`` bytes of it (a nearly full disk; remove
    the file to free the space). Skipped where this process may not mount; unmounted after the test.
    """
    import subprocess

    mounted = []

    def mount(at, size=None, free=None):
        at.mkdir(parents=True, exist_ok=True)
        opts = ["-o", f"size={size}"] if size else []
        proc = subprocess.run(["mount", "-t", "tmpfs", *opts, "tmpfs", str(at)], capture_output=True, text=True)
        if proc.returncode != 0:
            pytest.skip(f"cannot mount a tmpfs here: {proc.stderr.strip()}")
        mounted.append(at)
        if free is not None:
            st = os.statvfs(at)
            (at / "fill").write_bytes(b"\0" * max(st.f_bavail * st.f_frsize - free, 0))
        return at

    yield mount
    for at in reversed(mounted):
        subprocess.run(["umount", str(at)], check=False)


# ---- property-based testing: a fixed seed and a bounded budget unless HYPOTHESIS_PROFILE=fuzz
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
